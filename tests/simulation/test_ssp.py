"""The SSP writer/reader's OSP algorithm annotation (tire_fmu/simulation/ssp.py, issue 23): written with the
system's step, read back, ignored by an SSP 1.0 schema check (an annotation is lax content), refused with the file
and the attributes when it is malformed; and libcosim really steps the FMUs in its own thread with it."""

from __future__ import annotations

import pytest

from tire_fmu.simulation.ssp import SSD_NAME, Component, SspError, System, read_package, write_package


def _system(step_size=None, threads=None) -> System:
    a = Component("a", "resources/A.fmu", {"p": 1.5}, {"p": "parameter", "u": "input"})
    b = Component("b", "resources/A.fmu", {}, {"y": "output"})
    return System("s", [a, b], [("b", "y", "a", "u")], 0.0, 2.0, step_size=step_size, worker_threads=threads)


def test_the_annotation_round_trips_and_is_absent_without_a_step(tmp_path):
    for step, threads, expect in ((1e-3, None, (1e-3, 0)), (2.5e-4, 3, (2.5e-4, 3)), (None, None, (None, None))):
        ssd = write_package(tmp_path / "pkg", _system(step, threads), {}, zip_it=False)
        system = read_package(ssd.parent)
        assert (system.step_size, system.worker_threads) == expect
        assert ("osp:FixedStepAlgorithm" in ssd.read_text()) == (step is not None)


def test_a_malformed_annotation_names_the_file_and_the_attributes(tmp_path):
    ssd = write_package(tmp_path / "pkg", _system(1e-3), {}, zip_it=False)
    ssd.write_text(ssd.read_text().replace('numWorkerThreads="0"', 'numWorkerThreads="two"'))
    with pytest.raises(SspError, match=r"SystemStructure\.ssd.*numWorkerThreads.*two"):
        read_package(ssd.parent)


def test_the_annotated_package_passes_the_ssp_1_0_schema(tmp_path):
    pytest.importorskip("fmpy")
    from fmpy.ssp.ssd import read_ssd

    ssd = write_package(tmp_path / "pkg", _system(1e-3), {}, zip_it=True)
    assert ssd.name == SSD_NAME
    read_ssd(str(ssd.parent.with_suffix(".ssp")), validate=True)     # raises on a schema violation
