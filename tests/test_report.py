"""make report: the executed notebooks as static HTML, every figure in its gallery."""
from prlib.paper import report
from prlib.paper.paths import FIGURES, ROOT


def test_report_shows_every_figure_and_links_every_notebook(tmp_path):
    index = report.build(tmp_path / "report")
    html = index.read_text()
    figures = sorted(p.relative_to(FIGURES).as_posix() for p in FIGURES.rglob("*.png"))
    assert figures, "no committed figures to show"
    for f in figures:
        assert f"src='figures/{f}'" in html, f
        assert (tmp_path / "report" / "figures" / f).read_bytes() == (FIGURES / f).read_bytes()
    for nb in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        assert f"href='{nb.stem}.html'" in html and (tmp_path / "report" / f"{nb.stem}.html").exists()
    assert "<th>the paper</th><th>ours</th><th>verdict</th>" in html
    assert "premises not met" in html  # the claims table is there, with its verdicts
    # the API reference beside the notebooks, with the configuration's field docstrings
    assert "href='api/prlib.html'" in html
    api = tmp_path / "report" / "api" / "prlib"
    assert {"config.html", "reuse.html", "library.html", "domain.html"} <= {p.name for p in api.iterdir()}
    config_page = (api / "config.html").read_text()
    assert "probability of the" in config_page and "eps_step" in config_page
    assert "policy_gain" in (api / "reuse.html").read_text()
