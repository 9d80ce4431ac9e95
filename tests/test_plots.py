"""The figures (prlib.paper.plots): a figure is saved as a PNG of its size at 120 dpi, with
no timestamp, to the folder of the Output given and nowhere else (with no output=:
build/session/figures); a run's Output never is the committed figures/ unless the run is
the paper's; the band around a mean is the Output's (std or CI), but Fig. 9's, always the
CI, says so; what the shared style draws (the map's cells) and the labels of the tasks."""
import struct
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from prlib.domain import OFFICE, Domain, Task  # noqa: E402
from prlib.paper import config, paths, plots  # noqa: E402
from prlib.paper.config import PAPER, ConfigError  # noqa: E402
from prlib.paper.experiments.sec6_baselines import Baselines  # noqa: E402
from prlib.paper.experiments.sec63_plpr import Scratch  # noqa: E402
from prlib.paper.paths import FIGURES, Output  # noqa: E402
from prlib.paper.plots import style  # noqa: E402


@pytest.fixture
def elsewhere(elsewhere):
    """The checkout-free folder of conftest.py, with every figure closed afterwards."""
    yield elsewhere
    plt.close("all")


def _files(folder):
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def _chunks(png: bytes) -> list[tuple[bytes, bytes]]:
    """The (type, data) chunks of a PNG file."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    out, i = [], 8
    while i < len(png):
        n, = struct.unpack(">I", png[i:i + 4])
        out.append((png[i + 4:i + 8], png[i + 8:i + 8 + n]))
        i += 12 + n
    return out


def _two_runs():
    """Two runs of gain 0 and 1 at every one of 30 episodes (egreedy), and random at 0."""
    gains = np.stack([np.zeros((2, 30)), np.concatenate([np.zeros((1, 30)), np.ones((1, 30))])])
    return Baselines(strategies=np.array(["random", "egreedy"]), gains=gains)


# ---------------------------------------------------------------- where and how a figure is saved
def test_a_figure_goes_where_its_output_says(elsewhere, capsys):
    fig = plots.fig1_office_domain(OFFICE, [Task((18, 1), "omega")], name="f3.png", output="here")
    assert (elsewhere / "here" / "f3.png").is_file()
    out = paths.output_for(config.from_flat({"runs": 3}), "run")  # a run's output: nothing remembered
    plots.style.save(fig, "f3b.png")
    assert not (elsewhere / "run" / "f3b.png").exists()
    assert (elsewhere / "build" / "session" / "figures" / "f3b.png").is_file()
    assert "no output folder chosen" in capsys.readouterr().out
    plots.style.save(fig, "f3c.png", out)
    assert (elsewhere / "run" / "f3c.png").is_file()


def test_every_figure_is_written_to_the_outputs_folder_and_nowhere_else(elsewhere):
    out = paths.output_for(config.from_flat({"runs": 3}), "run", band="ci")
    plots.fig2_exploration_baselines(_two_runs(), window=1, name="f2.png", output=out)
    plots.fig1_office_domain(OFFICE, [Task((18, 1), "omega")], name="f1.png", output=out)
    assert _files(elsewhere) == ["run", "run/f1.png", "run/f2.png"]  # no build/session, no temporary file


def test_save_writes_a_png_of_the_figures_size_to_the_folder_given_and_nowhere_else(elsewhere, monkeypatch):
    """A 2 x 1 inch figure whose frame fills it, saved with bbox_inches="tight" (0.1 inch of
    padding each side) at 120 dpi: (2 + 0.2) x 120 = 264 by (1 + 0.2) x 120 = 144 pixels;
    120 dpi is 4724 pixels per metre.  output= wins over PRLIB_OUTPUT (not even created)."""
    monkeypatch.setenv("PRLIB_OUTPUT", str(elsewhere / "redirect"))
    fig = plt.figure(figsize=(2, 1))
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xticks([])
    ax.set_yticks([])
    assert style.save(fig, "a.png", "out") is fig
    assert _files(elsewhere) == ["out", "out/a.png"]  # no temporary file, no other folder
    chunks = _chunks((elsewhere / "out" / "a.png").read_bytes())
    kinds = [k for k, _ in chunks]
    assert kinds[0] == b"IHDR" and struct.unpack(">II", chunks[0][1][:8]) == (264, 144)
    assert struct.unpack(">IIB", dict(chunks)[b"pHYs"]) == (4724, 4724, 1)
    assert not {b"tEXt", b"iTXt", b"zTXt", b"tIME"} & set(kinds)  # no software, no date: reproducible bytes


def test_a_paper_figure_is_the_same_bytes_twice_and_without_a_name_is_not_written(elsewhere):
    tasks = [Task((18, 1), "omega"), Task((2, 2), "omega1")]
    plots.fig1_office_domain(OFFICE, tasks, name="f1.png", output="a")
    plots.fig1_office_domain(OFFICE, tasks, name="f1.png", output=Output(elsewhere / "b"))
    assert (elsewhere / "a" / "f1.png").read_bytes() == (elsewhere / "b" / "f1.png").read_bytes()
    fig = plots.fig1_office_domain(OFFICE, tasks)  # no name: drawn, not saved
    assert _files(elsewhere) == ["a", "a/f1.png", "b", "b/f1.png"]
    labels = {t.get_text() for t in fig.axes[0].texts}
    assert {"Ω", "Ω₁"} <= labels and {f"R{r}" for r in range(15)} <= labels  # every task, every room


@pytest.mark.parametrize("how", ["output", "PRLIB_OUTPUT"])
def test_a_run_other_than_the_papers_gets_no_output_in_the_committed_figures(how, monkeypatch):
    """A notebook's figures go to its output_for(cfg, output): for the smoke run, figures/
    is refused before any figure is drawn, by output= or by the redirect, and nothing in
    figures/ changes; its default output is build/smoke/figures."""
    monkeypatch.delenv("PRLIB_OUTPUT", raising=False)
    smoke = config.load("smoke")
    before = _files(FIGURES)
    if how == "PRLIB_OUTPUT":
        monkeypatch.setenv("PRLIB_OUTPUT", str(FIGURES))
    with pytest.raises(ConfigError, match="holds the committed figures; only the paper's configuration"):
        paths.output_for(smoke, FIGURES if how == "output" else "")
    monkeypatch.delenv("PRLIB_OUTPUT", raising=False)
    out = paths.output_for(smoke)
    assert out.folder == paths.BUILD / "smoke" / "figures" and not out.folder.is_relative_to(FIGURES)
    assert paths.output_for(PAPER).folder == FIGURES  # the paper's run writes the committed figures
    assert _files(FIGURES) == before


# ---------------------------------------------------------------- the band
@pytest.mark.parametrize("kind, half", [("std", 0.5), ("ci", 0.98)])
def test_fig2_draws_the_mean_over_runs_with_the_band_of_its_output(elsewhere, kind, half):
    """Two runs of gain 0 and 1 at every episode (window 1): mean 0.5; the band is +-0.5
    (population std) or +-0.98 (1.96 x sample std 0.7071 / sqrt 2), as Output.band says."""
    out = paths.output_for(config.from_flat({"runs": 3}), "run", band=kind)
    fig = plots.fig2_exploration_baselines(_two_runs(), window=1, output=out)
    ax = fig.axes[0]
    lines = [ln for ln in ax.lines if ln.get_label() in plots.sec6.FIG2_LABELS.values()]
    assert [ln.get_label() for ln in lines] == ["random", "ε-greedy (ε: 0 → +0.0005 / episode)"]
    assert np.array_equal(lines[0].get_ydata(), np.zeros(30)) and np.allclose(lines[1].get_ydata(), 0.5)
    y = ax.collections[1].get_paths()[0].vertices[:, 1]  # the band of egreedy
    assert np.isclose(y.min(), 0.5 - half, atol=1e-3) and np.isclose(y.max(), 0.5 + half, atol=1e-3)
    spread = "± 1 std" if kind == "std" else "with 95% CI"
    assert ax.get_title() == f"Learning from scratch on Ω: mean {spread} over 2 runs (moving average of 1 episodes)"


def test_a_plain_folder_draws_the_std_band():
    assert plots.band_kind("some/folder") == "std" and plots.band_kind(None) == "std"
    assert plots.band_kind(Output(FIGURES, "ci")) == "ci"


@pytest.mark.parametrize("kind", ["std", "ci"])
def test_fig9_draws_the_ci_band_whatever_the_output_and_says_so_under_std(elsewhere, kind):
    """Fig. 9: two executions of gains 0 and 1 on every task: the band is +-0.98 (the CI)
    for either Output.band; under "std" the figure's title says why it is not +-1 std."""
    nt = 4
    run = SimpleNamespace(deltas=np.array([0.0]), gain=np.stack([[np.zeros(nt), np.ones(nt)]]))
    scratch = Scratch(strategies=np.array(["egreedy"]), order=np.tile(np.arange(nt), (2, 1)),
                      gain=np.stack([[np.zeros(nt), np.ones(nt)]]))
    fig = plots.fig9_plpr_gain(run, scratch, output=Output(elsewhere, kind))
    for ax in fig.axes[:2]:
        y = ax.collections[0].get_paths()[0].vertices[:, 1]
        assert np.isclose(y.min(), 0.5 - 0.98, atol=1e-3) and np.isclose(y.max(), 0.5 + 0.98, atol=1e-3)
        assert ax.get_title().endswith("95 % CI band")
    said = fig._suptitle.get_text() if fig._suptitle is not None else ""
    assert ("not ± 1 std" in said) == (kind == "std")


# ---------------------------------------------------------------- what the style draws
def test_task_labels_are_omega_with_subscripts():
    assert [plots.task_label(n) for n in ("omega", "omega3", "omega12", "tau")] == ["Ω", "Ω₃", "Ω₁₂", "tau"]


def test_the_map_image_colours_walls_corridors_and_each_room():
    """draw_map's image: 0 for a wall, 1 for a free cell of no room (corridor, door), 2 + r
    for a cell of room r."""
    d = Domain.from_text("-cr\nrcr", name="tiny")  # the two r columns are two rooms
    fig, ax = plt.subplots()
    style.draw_map(ax, d)
    img = np.asarray(ax.images[0].get_array())
    rooms = {int(d.rooms[0, 2]), int(d.rooms[1, 0])}
    assert rooms == {0, 1} and d.rooms[0, 2] == d.rooms[1, 2]
    r0, r1 = 2 + d.rooms[1, 0], 2 + d.rooms[0, 2]
    assert img.tolist() == [[0, 1, r1], [r0, 1, r1]]
    plt.close(fig)
