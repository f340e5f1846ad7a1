/*
 * A tiny scan of an extracted FMU's modelDescription.xml for the C hosts (fmu_build/c_host/tire_host.c,
 * benchmarks/threads_host.c): read a file, an attribute of an element, a variable's value reference.  No XML
 * library: the FMU's own modelDescription.xml is regular (one ScalarVariable element per line, attributes quoted).
 */
#ifndef TIRE_FMU_MD_SCAN_H
#define TIRE_FMU_MD_SCAN_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); buf = NULL; }
    if (buf) buf[n] = '\0';
    fclose(f);
    return buf;
}

/* Copy the value of attribute `attr` of the first element starting at or after `from` into out. */
static int attribute(const char *from, const char *attr, char *out, size_t size) {
    char key[64];
    snprintf(key, sizeof key, " %s=\"", attr);
    const char *end_tag = strchr(from, '>');
    const char *p = strstr(from, key);
    if (!p || (end_tag && p > end_tag)) return 0;
    p += strlen(key);
    const char *q = strchr(p, '"');
    if (!q || (size_t)(q - p) >= size) return 0;
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = '\0';
    return 1;
}

/* Value reference of the ScalarVariable called `name` (tiny scan of modelDescription.xml, no XML lib). */
static long value_reference(const char *xml, const char *name) {
    char key[128];
    snprintf(key, sizeof key, "<ScalarVariable name=\"%s\"", name);
    const char *p = strstr(xml, key);
    char vr[32];
    if (!p || !attribute(p, "valueReference", vr, sizeof vr)) return -1;
    return strtol(vr, NULL, 10);
}

#endif
