"""make report: the executed notebooks as static HTML, every figure in its gallery."""
import json
import re
from html import escape

from prlib.paper import claims, report
from prlib.paper.claims.evidence import verdict_line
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
    assert "<th>the paper</th><th>ours (100 runs where run)</th><th>verdict</th>" in html
    # the verdicts in the words of every other place: the 100-run verdict, then this run's
    decided = claims.committed()
    for r in json.loads((FIGURES / "claims.json").read_text()):
        words = verdict_line(r, decided.get(r["id"])).partition(": ")[2]
        assert f"<td class='v'>{escape(words)}</td>" in html, r["id"]
    # the API reference: the algorithms' modules listed before the paper's, every link a page
    assert "href='api/prlib.html'" in html
    links = re.findall(r"href='(api/[^']+)'", html)
    first_paper = next(i for i, h in enumerate(links) if h.startswith("api/prlib/paper/"))
    assert all(not h.startswith("api/prlib/paper/") for h in links[:first_paper])
    assert any(h == "api/prlib/reuse.html" for h in links[:first_paper])
    for h in links:
        assert (tmp_path / "report" / h).exists(), h
    api = tmp_path / "report" / "api" / "prlib"
    settings_page = (api / "settings.html").read_text()
    assert "probability of the" in settings_page and "eps_step" in settings_page
    assert "policy_gain" in (api / "reuse.html").read_text()
    assert (api / "paper" / "config.html").exists()
