"""``python -m prlib.paper.report``: the executed notebooks as a static HTML report,
readable in a browser without Jupyter.

``build/report/index.html`` links each notebook's page (rendered by nbconvert) and
the API reference of the package (``api/prlib.html``, rendered by pdoc from the
docstrings, the configuration's field docstrings among them: the algorithms first, then
the reproduction of the paper), shows a gallery of every figure and the claims table in
the words of every other place (:func:`prlib.paper.claims.evidence.verdict_line`: the
100-run verdict, this run's and the stability share).
"""
from __future__ import annotations

import argparse
import html
import json
import shutil
import sys
from pathlib import Path

from .paths import BUILD, FIGURES, ROOT

NOTEBOOKS = ROOT / "notebooks"


def _title(nb) -> str:
    for c in nb.cells:
        if c.cell_type == "markdown":
            for line in c.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return "notebook"


#: The two layers of the API reference, in the order a newcomer reads them.
LAYERS = (("The algorithms", "prlib", ("domain", "exploration", "reuse", "library", "theory", "transfer",
                                        "envs", "kernels", "settings", "results", "checks")),
          ("The reproduction of the paper", "prlib.paper",
           ("config", "experiments", "claims", "plots", "paths", "reproduce", "report", "sweep",
            "analysis", "parameters")))


def api_links() -> str:
    """The API reference's entry points, the algorithms' modules before the paper's."""
    import importlib.util

    out = []
    for title, package, names in LAYERS:
        mods = [n for n in names if importlib.util.find_spec(f"{package}.{n}") is not None]
        path = package.replace(".", "/")
        items = ", ".join(f"<a href='api/{path}/{n}.html'><code>{n}</code></a>" for n in mods)
        out.append(f"<li>{html.escape(title)} (<code>{package}</code>): {items}</li>")
    return "<ul>" + "".join(out) + "</ul>"


def api(out: Path) -> Path:
    """The API reference of every prlib module, as HTML under ``out`` (pdoc)."""
    import pdoc
    import pdoc.render

    pdoc.render.configure(docformat="restructuredtext", show_source=False,
                          footer_text="prlib: Probabilistic Policy Reuse, reproduced")
    shutil.rmtree(out, ignore_errors=True)
    pdoc.pdoc("prlib", output_directory=out)
    return out / "prlib.html"


def build(out: Path = BUILD / "report", figures: Path = FIGURES, notebooks: Path = NOTEBOOKS) -> Path:
    """Render every ``notebooks/NN_*.ipynb``, the API reference (``out/api``) and write
    ``out/index.html``."""
    import nbformat
    from nbconvert import HTMLExporter

    out.mkdir(parents=True, exist_ok=True)
    api(out / "api")
    exporter = HTMLExporter(template_name="lab")
    pages = []
    for p in sorted(notebooks.glob("[0-9][0-9]_*.ipynb")):
        nb = nbformat.read(p, as_version=4)
        body, _ = exporter.from_notebook_node(nb)
        (out / f"{p.stem}.html").write_text(body, encoding="utf-8")
        pages.append((p.stem, _title(nb)))
    shutil.rmtree(out / "figures", ignore_errors=True)
    (out / "figures").mkdir()
    figs = []
    for f in sorted(figures.rglob("*.png")):
        rel = f.relative_to(figures)
        dest = out / "figures" / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f, dest)
        figs.append(rel.as_posix())
    from .claims import committed
    from .claims.evidence import verdict_line

    records = json.loads((figures / "claims.json").read_text()) if (figures / "claims.json").exists() else []
    decided = committed()  # the 100-run records: the verdict that stands
    e = html.escape

    def row(r: dict) -> str:
        d = decided.get(r["id"], r)
        line = verdict_line(r, decided.get(r["id"])).partition(": ")[2]
        return (f"<tr><td>{e(r['id'])}</td><td>{e(r.get('figure', ''))}</td><td>{e(r.get('paper', ''))}</td>"
                f"<td>{e(d.get('ours', ''))}</td><td class='v'>{e(line)}</td>"
                f"<td class='ev'>{e(d['evidence'])}</td></tr>")

    rows = "\n".join(row(r) for r in records)
    links = "\n".join(f"<li><a href='{e(s)}.html'>{e(t)}</a></li>" for s, t in pages)
    gallery = "\n".join(f"<figure><a href='figures/{e(f)}'><img src='figures/{e(f)}' alt='{e(f)}'></a>"
                        f"<figcaption>{e(f)}</figcaption></figure>" for f in figs)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>prlib: Probabilistic Policy Reuse (Fernández &amp; Veloso 2013), reproduced</title>
<style>
body {{ font-family: sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; }}
table {{ border-collapse: collapse; font-size: 0.9em; }} td, th {{ border: 1px solid #ccc; padding: 4px 6px; vertical-align: top; }}
td.ev {{ font-size: 0.85em; color: #333; }} td.v {{ white-space: nowrap; }}
.gallery {{ display: flex; flex-wrap: wrap; gap: 12px; }}
figure {{ width: 370px; margin: 0; }} figure img {{ width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.8em; color: #555; }}
</style></head><body>
<h1>prlib: Probabilistic Policy Reuse, reproduced</h1>
<p>Fernández &amp; Veloso (2013), <i>Learning domain structure through probabilistic policy reuse in
reinforcement learning</i>, Progress in Artificial Intelligence 2(1):13–27. The notebooks, executed at
the paper's scale, with every figure and the verdict of every claim.</p>
<h2>Notebooks</h2><ol>{links}</ol>
<p><a href='api/prlib.html'>The API reference</a> of the package (every module, function and
configuration field, from the docstrings):</p>{api_links()}
<h2>Claims</h2>
<table><tr><th>id</th><th>figure</th><th>the paper</th><th>ours (100 runs where run)</th><th>verdict</th><th>evidence</th></tr>
{rows}</table>
<h2>Figures</h2><div class="gallery">{gallery}</div>
</body></html>
"""
    (out / "index.html").write_text(page, encoding="utf-8")
    return out / "index.html"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--output", type=Path, default=BUILD / "report")
    args = ap.parse_args(argv)
    index = build(args.output)
    print(f"wrote {index.relative_to(ROOT) if index.is_relative_to(ROOT) else index}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
