"""Where prlib reads and writes (prlib.paper.paths): the Output of a configuration (its
folder: the committed figures/ for the paper's only, build/<run name>/figures for any
other; its band), the run names, folders given relative to the working directory and
never inside the package, the tests' redirect PRLIB_OUTPUT, and the cache."""
import os
from pathlib import Path

import pytest

from prlib.checks import PrlibError
from prlib.domain import Domain
from prlib.paper import config, paths
from prlib.paper.config import PAPER, ConfigError
from prlib.paper.paths import BUILD, CHECKOUT, FIGURES, ROOT, Output, output_for, run_name

#: 9 deltas and 19 checkpoints: their keys make more than 80 characters.
LONG = {"deltas": [0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0],
        "checkpoints": list(range(10, 200, 10))}


@pytest.fixture
def no_redirect(monkeypatch):
    """In the checkout, without the tests' redirect."""
    monkeypatch.delenv("PRLIB_OUTPUT", raising=False)


def _files(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


# ---------------------------------------------------------------- the Output
def test_an_output_is_its_folder_wherever_a_path_is_expected(tmp_path):
    out = Output(tmp_path / "f", "ci")
    assert os.fspath(out) == str(out) == str(tmp_path / "f")
    assert out / "x.png" == tmp_path / "f" / "x.png" and isinstance(out / "x.png", Path)
    assert Path(out) == tmp_path / "f" and Output(tmp_path / "f").band == "std"
    with pytest.raises(AttributeError):
        out.band = "std"  # frozen: a run's output does not change under it


def test_output_for_takes_the_band_and_refuses_another(elsewhere):
    cfg = config.from_flat({"runs": 3})
    assert output_for(cfg).band == "std" and output_for(cfg, band="ci").band == "ci"
    with pytest.raises(PrlibError, match=r"^band: must be one of 'std', 'ci', got 'sem'$"):
        output_for(cfg, band="sem")


# ---------------------------------------------------------------- run names
def test_output_rule(no_redirect):
    assert run_name(config.load(ROOT / "params" / "smoke.yaml")) == "smoke"
    assert run_name(config.PAPER.with_readings(wall="endpoint")) == "readings/wall=endpoint"
    assert run_name(config.from_flat({"runs": 3})) == "custom/runs=3"
    assert run_name(config.from_flat({"runs": 3, "alpha": 0.1})) == "custom/runs=3+alpha=0.1"  # in the params files' order
    long = run_name(config.from_flat(LONG))
    key = config.from_flat(LONG).key
    # 9 deltas make 40 characters, 19 checkpoints 68: only the deltas fit in 60
    assert long == f"custom/deltas=0,0.125,0.25,0.375,0.5,0.625,0.75,0.875,1+...-{key}"
    with pytest.raises(config.ConfigError, match="only the paper's configuration"):
        output_for(config.from_flat({"runs": 3}), FIGURES)
    assert output_for(config.PAPER).folder == FIGURES
    assert output_for(config.from_flat({"runs": 3})).folder.is_relative_to(BUILD)


def test_run_names_are_the_params_files_the_readings_or_the_keys_changed():
    assert run_name(PAPER) == "paper" and run_name(config.load("repetitions100")) == "repetitions100"
    a, b = config.from_flat({"runs": 3}), config.from_flat({"runs": 4})
    assert run_name(a) != run_name(b)
    assert run_name(PAPER.with_readings(wall="endpoint", noise="along")) == "readings/wall=endpoint+noise=along"
    # the readings and another key: a custom run, named by both
    mixed = config.from_flat({"runs": 3, "wall": "endpoint"})
    assert run_name(mixed) == "custom/runs=3+wall=endpoint"


def test_a_name_is_hashed_only_past_80_characters():
    short = run_name(config.from_flat({"deltas": LONG["deltas"]}))
    assert short == "custom/deltas=0,0.125,0.25,0.375,0.5,0.625,0.75,0.875,1"  # 47 characters: no hash
    assert len(paths.changed(config.from_flat(LONG))) > 60
    assert paths.changed(config.from_flat(LONG)).endswith(f"+...-{config.from_flat(LONG).key}")
    # a value no folder name holds (a map of the user's own, by its cells) is hashed whole
    mine = config.Config(map=Domain.from_text("cc\ncc", name="mine"))
    assert run_name(mine) == f"custom/settings-{mine.key}"


# ---------------------------------------------------------------- inside the checkout
@pytest.mark.parametrize("how", ["output", "PRLIB_OUTPUT"])
def test_output_for_refuses_the_committed_figures_for_a_non_paper_configuration(how, monkeypatch):
    """However figures/ is named (output=, or the tests' redirect), only params/paper.yaml
    may write there: the smoke run, two runs, would overwrite the paper's figures."""
    smoke = config.load("smoke")
    if how == "PRLIB_OUTPUT":
        monkeypatch.setenv("PRLIB_OUTPUT", str(FIGURES))
    else:
        monkeypatch.delenv("PRLIB_OUTPUT", raising=False)
    before = _files(FIGURES)
    with pytest.raises(ConfigError) as e:
        output_for(smoke, FIGURES if how == "output" else "")
    assert str(e.value) == (f"{how}: {FIGURES} holds the committed figures; only the paper's "
                            "configuration (params/paper.yaml) may write there")
    assert output_for(PAPER, FIGURES if how == "output" else "").folder == FIGURES  # the paper's may
    assert _files(FIGURES) == before


def test_the_defaults_live_under_the_checkout_from_any_folder_in_it(monkeypatch, no_redirect):
    monkeypatch.chdir(ROOT / "docs")
    assert CHECKOUT == ROOT and paths.home() == ROOT
    assert output_for(config.from_flat({"runs": 3})).folder == BUILD / "custom" / "runs=3" / "figures"


# ---------------------------------------------------------------- anywhere else
def test_outside_the_checkout_defaults_go_under_the_working_directory(elsewhere, capsys):
    cfg = config.from_flat({"runs": 3})
    out = paths.output_for(cfg)
    assert out == paths.Output(elsewhere / "build" / paths.run_name(cfg) / "figures", "std")
    assert out.folder == elsewhere / "build" / "custom" / "runs=3" / "figures" and out.folder.is_dir()
    assert paths.output_for(PAPER).folder == elsewhere / "build" / "paper" / "figures"  # never the checkout's
    assert paths.output_for(cfg, band="ci").band == "ci" and out.band == "std"  # what its bands show
    assert paths.cache_dir() == elsewhere / "cache"
    assert f"figures and claims go to: {out.folder}" in capsys.readouterr().out  # printed when chosen


def test_a_relative_output_is_relative_to_the_working_directory(elsewhere):
    assert paths.output_for(config.from_flat({"runs": 3}), "mine").folder == elsewhere / "mine"
    assert paths.figures_dir("other/figs") == elsewhere / "other" / "figs"


def test_nothing_is_written_inside_the_package(elsewhere):
    pkg = Path(paths.__file__).parent
    with pytest.raises(ConfigError, match="inside the installed package"):
        paths.output_for(config.from_flat({"runs": 3}), pkg / "figures")
    with pytest.raises(ConfigError, match="inside the installed package"):
        paths.figures_dir(pkg.parent / "prlib" / "x")
    assert not (pkg / "figures").exists() and not (pkg.parent / "prlib" / "x").exists()


def test_the_redirect_wins_over_output_and_a_figure_follows_it(elsewhere, monkeypatch):
    monkeypatch.setenv("PRLIB_OUTPUT", "redirect")
    assert output_for(config.from_flat({"runs": 3}), "mine").folder == elsewhere / "redirect"
    assert not (elsewhere / "mine").exists()
    assert paths.figures_dir() == elsewhere / "redirect"  # no output= given: the redirect
    assert paths.figure_path("f.png", "given") == elsewhere / "given" / "f.png"  # output= wins here
    out = Output(elsewhere / "an-output")
    assert paths.figure_path("f.png", out) == elsewhere / "an-output" / "f.png"  # an Output: its folder
    assert paths.resolve("a/../b") == elsewhere / "b"


def test_with_nothing_chosen_a_figure_goes_to_build_session(elsewhere, capsys):
    assert paths.figures_dir() == elsewhere / "build" / "session" / "figures"
    assert (elsewhere / "build" / "session" / "figures").is_dir()
    assert "no output folder chosen" in capsys.readouterr().out


def test_the_cache_follows_prlib_cache_relative_to_the_working_directory(elsewhere, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", "c/d")
    assert paths.cache_dir() == elsewhere / "c" / "d" and (elsewhere / "c" / "d").is_dir()
    assert _files(elsewhere) == ["c", "c/d"]
