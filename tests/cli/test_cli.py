"""The command line (tire_fmu.cli): one module per sub-command, the parser, the study kinds through ``run``."""

import argparse
import json
from pathlib import Path

import pytest

from tire_fmu.cli import identify as cli_identify
from tire_fmu.cli import sweep as cli_sweep
from tire_fmu.cli.main import SUBCOMMANDS, build_parser, main
from tire_fmu.studies import lsu_uq
from tire_fmu.studies.lsu_uq import SWEEP_METHODS
from tire_fmu.scenarios import load_scenario
from tire_fmu import uq

REPO = Path(__file__).resolve().parents[2]


def test_every_subcommand_is_one_module():
    names = []
    for module in SUBCOMMANDS:
        sub = argparse.ArgumentParser().add_subparsers(dest="command")
        module.add_subcommands(sub)
        (name, parser), = sub.choices.items()          # one sub-command per module, named after it ("_" -> "-")
        assert name == module.__name__.rsplit(".", 1)[1].replace("_", "-") and callable(parser.get_default("func"))
        names.append(name)
    assert names == ["run", "modes", "bench", "build", "validate", "identify", "sweep", "tir", "road-eval"]


def test_sweep_methods_come_from_the_collocation_registry():
    assert tuple(cli_sweep.METHOD_CHOICES) == SWEEP_METHODS == (*uq.METHODS, "mcs")
    assert build_parser().parse_args(["sweep", "pcm_lsu", "--method", "tensor"]).method == "tensor"


def test_identify_resume_file_depends_on_the_settings(tmp_path):
    parse = build_parser().parse_args
    a = parse(["identify", "uniformity", "--out", str(tmp_path), "--resume"])
    b = parse(["identify", "uniformity", "--out", str(tmp_path), "--resume", "--seed", "1"])
    c = parse(["identify", "uniformity", "--out", str(tmp_path), "--resume", "--workers", "1"])
    assert cli_identify.evaluations_file(parse(["identify", "static"])) is None
    fa, fb, fc = (cli_identify.evaluations_file(x) for x in (a, b, c))
    assert fa.parent == tmp_path and fa.name.startswith("identify_uniformity_evaluations_")
    assert fa != fb and fa == fc                   # the worker count does not change the evaluations


@pytest.mark.slow
def test_run_a_study_kind_and_an_unknown_kind(tmp_path, capsys):
    text = (REPO / "scenarios" / "pcm_lsu.toml").read_text().replace('model = "lsu" ', 'model = "stand_in" ')
    (tmp_path / "stand_in.toml").write_text(text)
    assert main(["run", str(tmp_path / "stand_in.toml"), "--backend", "python", "--out", str(tmp_path), "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["kind"] == "lsu_uq" and s["studies"]["sweep"]["points"] == 21
    # the study's numbers are those of the same sweep run directly (library call, in this process)
    spec = load_scenario(REPO / "scenarios" / "pcm_lsu.toml")
    spec["uq"]["model"] = "stand_in"
    ref = lsu_uq.run_sweep(spec, tmp_path / "direct", workers=0, progress=False)
    for k in ("RFV_mean_N", "RFV_std_N", "RFV1H_mean_N", "RFV1H_std_N"):
        assert s["studies"]["sweep"][k] == pytest.approx(ref[k], rel=1e-12), k
    (tmp_path / "bad.toml").write_text('kind = "no_such_kind"\n')
    assert main(["run", str(tmp_path / "bad.toml"), "--out", str(tmp_path)]) == 2
    assert "unknown scenario kind 'no_such_kind'" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["sweep", "radial_stiffness"], ["sweep", "pcm_lsu", "--points", "20"]])
def test_sweep_refuses_wrong_inputs(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)           # the default --out is results/<name> under the working directory
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []    # a refused sweep writes nothing (it left an empty results/pcm_lsu/)
