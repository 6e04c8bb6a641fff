"""Sphinx extension: the Verification and Performance pages, written from the results files.

At ``builder-inited`` every ``benchmarks/results/*.json`` (and the small CSV files of
``benchmarks/results`` and ``benchmarks/figures``) becomes a Markdown page under
``docs/_generated/results/``, and two index pages, ``docs/_generated/verification.md`` and
``docs/_generated/performance.md``, list them with their provenance. No number on these pages
is typed by hand: every value is read from a file when the docs are built.

The renderer is generic, because the files differ in shape: a dict's scalar entries become a
two-column table, a list of dicts a table with one row per entry, a dict of dicts of scalars a
table with one row per key, and deeper nesting a section per key (flattened to dotted keys
below the fourth heading level). A top-level ``notes`` list of strings is shown as a list
of paragraphs before the tables, untruncated. The provenance keys ``machine``, ``date``,
``versions`` and ``command`` are shown first, or "not recorded" when a file lacks them.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

PROVENANCE = ("machine", "date", "versions", "command")
NESTED = ("provenance", "meta", "metadata")  # where a file may keep those keys instead
NOT_RECORDED = "not recorded"
MAX_LIST = 12  # list entries shown in a table cell before "... (n entries)"
MAX_STRING = 400  # characters of a string shown in a table cell
MAX_CSV_BYTES = 8000  # CSV files up to this size are shown as tables, larger ones described
MAX_DEPTH = 4  # deepest heading level; below it nested dicts are flattened to dotted keys

# Which page a results file belongs on; a file not named here goes to Verification.
PERFORMANCE = ("speed", "bench_fsi", "bench_fsi_inertia", "convergence-", "bench_drag",
               "bench_ode", "bench_table", "peer_ngsolve", "fsi_linear")
# One line per known file: what it holds (no numbers: those come from the file).
DESCRIPTIONS = {
    "bad_inputs": "Bad or extreme CLI inputs, each in a fresh process under time and memory "
                  "limits: how each one ended.",
    "bench_fsi": "The paper's full-model run (§4.2) with every output file and figure: its "
                 "diagnostics and its cost.",
    "bench_fsi_inertia": "The paper's full-model run with the fluid's inertia "
                         "(`fluid_inertia`).",
    "bench_drag": "The drag solver on the sphere at h/R = 0.01: unknowns, seconds and the true "
                  "error per rtol, and the cost against the gap.",
    "bench_ode": "The reduced model's runs of the paper (§4.1) at rtol 1e-8: seconds, and the "
                 "errors against rtol 1e-12.",
    "bench_table": "A drag table built from an empty cache: wall seconds per point, the jobs, "
                   "the fit.",
    "peer_ngsolve": "The same drag solved with NGSolve, the peer comparison: unknowns, seconds "
                    "and the true error per refinement.",
    "calibrate-": "The reduced model derived from the full model's ball (`dragkit calibrate`): "
                  "modal reduction, law fits, and the distance of the reduced models to the "
                  "full model.",
    "calibrate-fsi-snapshots": "The paper's exponent law fitted to the full model's own "
                               "interfaces.",
    "csm": "The elastic solid on Turek and Hron's CSM benchmarks: CSM1's static sag, the "
           "frequencies of the bar linearised about it, and CSM3's swing with its frequency "
           "fitted over all periods, its period-averaged means and amplitudes and their spread; "
           "the notes say where the frequency's offset from the reference comes from.",
    "csm3-": "The elastic solid's time series on Turek and Hron's CSM3 benchmark, per mesh "
             "size and time step.",
    "fsi-paper-fig2-distance": "The paper's full-model run against the reduced model "
                               "(Fig. 2): the distance of their gaps h(t).",
    "fsi-paper-profile_h_min": "The interface of the paper's full-model run at its minimal "
                               "gap, in the profile format.",
    "fsi-paper-resolution1": "The paper's full-model run at resolution 1.",
    "fsi_convection": "The fluid's convective term (`fluid_convection`): the manufactured "
                      "solution's orders, the free stream on moving meshes, the skew form's "
                      "energy, the coarse scene at Re << 1, and runs with and without the "
                      "term.",
    "fsi_adapt": "The shipped sweep scenes with the resolution that follows the gap "
                 "(`run.adapt`), changed only in `fluid.mu`, the level and the damping: "
                 "status, minima, restitutions, refinements and their energy, cost; the "
                 "damping sensitivity; what another time grid moves each result by "
                 "(`frame_sensitivity`) and what a rerun by an earlier version of the "
                 "code does (`rerun_sensitivity`), and whether the ladder's noise floor, "
                 "with its retimed level-1 run, covers them (`noise_check`).",
    "fsi_convergence": "The paper's full-model run at successive resolutions: h_min, its time "
                       "and the restitution per level.",
    "fsi_linear": "The full model's coupled Jacobians factorized by SuperLU and by PARDISO "
                  "(fresh, and on a held analysis): where PARDISO should begin.",
    "fsi_newton": "The full model's coupled Newton solves near contact: failures by cause "
                  "and step size, iterations, and what a scaling of the solid's pressure "
                  "changes (issue 28, the solid's soft mode).",
    "fsi_rigid": "The full model's fluid around a rigid ball against the exact drags.",
    "fsi_ladder": "How honest the full model's error estimate is: the ladder of resolutions "
                  "0, 1, 2 (and level 1 retimed) against the paper's run at level 3 and "
                  "the exact rigid limit (ratio = distance / estimate, <= 1 when honest).",
    "fsi_sweep": "The full model's viscosity sweeps (N = 2 and N = 3): per viscosity the "
                 "minima by mechanism, the restitutions and the energy lost, each with its "
                 "error where a ladder of resolutions gave one, and their local slopes "
                 "against mu.",
    "solid": "The elastic solid alone: energy conservation in vacuum and its cost.",
    "speed": "Seconds per drag solve: mesh, assembly and solve, per solver.",
    "convergence-": "Accuracy against cost (`dragkit convergence`): refinement and tolerance "
                    "ladders.",
    "profile-sampling": "The profile body's sampling error against its estimate.",
}


def setup(app):
    app.add_config_value("dragkit_results_dirs", [], "env")
    app.add_config_value("dragkit_results_csv_dirs", [], "env")
    app.add_config_value("dragkit_benchmarks_dir", None, "env")
    app.connect("builder-inited", _write_pages)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


def _write_pages(app) -> None:
    config = app.config
    out = Path(app.srcdir) / "_generated"
    pages = write_pages([Path(d) for d in config.dragkit_results_dirs],
                        [Path(d) for d in config.dragkit_results_csv_dirs],
                        Path(config.dragkit_benchmarks_dir) if config.dragkit_benchmarks_dir
                        else None, out)
    app.env.dragkit_results_pages = pages


def write_pages(json_dirs: list[Path], csv_dirs: list[Path], benchmarks: Path | None,
                out: Path) -> list[Path]:
    """Write the result pages and the two index pages under ``out``; return their paths."""
    scripts = _scripts(benchmarks)
    entries = []  # (page kind, stem, title line, provenance dict, body lines)
    for directory in json_dirs:
        for path in sorted(directory.glob("*.json")):
            entries.append(_json_entry(path, scripts))
    for directory in csv_dirs:
        for path in sorted(directory.glob("*.csv")):
            entries.append(_csv_entry(path, scripts))
    written = []
    for _kind, stem, source, provenance, body in entries:
        lines = [f"# {_escape(stem)}", "", _description(stem), "",
                 f"Read from `{source}` when the documentation was built.", "",
                 "| provenance | |", "|---|---|"]
        lines += [f"| {key} | {_cell(provenance.get(key, NOT_RECORDED))} |"
                  for key in PROVENANCE + ("written by",)]
        lines += [""] + body
        written.append(_write(out / "results" / f"{_page_name(source)}.md", lines))
    for kind, title, intro in (
        ("verification", "Verification",
         "Checks of the solvers against exact results, literature benchmarks and each other, "
         "as recorded by the benchmark scripts in `benchmarks/`. Every table on these pages is "
         "generated from the results files when the documentation is built; rerun a benchmark "
         "to refresh its page. Each page shows the machine, date, versions and command that "
         "its file records, and \"not recorded\" for those it lacks."),
        ("performance", "Performance",
         "What a computation costs: seconds, unknowns and memory against the accuracy reached, "
         "as recorded by the benchmark scripts in `benchmarks/`. Every table on these pages is "
         "generated from the results files when the documentation is built. Times depend on "
         "the machine each file names (\"not recorded\" where a file lacks it)."),
    ):
        mine = [e for e in entries if e[0] == kind]
        lines = [f"# {title}", "", intro, "",
                 "| results file | what | machine | date | command |", "|---|---|---|---|---|"]
        for _, stem, source, provenance, _ in mine:
            lines.append(f"| [{_escape(source)}](results/{_page_name(source)}.md) | "
                         f"{_description(stem)} | "
                         f"{_cell(provenance.get('machine', NOT_RECORDED))} | "
                         f"{_cell(provenance.get('date', NOT_RECORDED))} | "
                         f"{_cell(provenance.get('command', NOT_RECORDED))} |")
        lines += ["", "```{toctree}", ":hidden:", ""]
        lines += [f"results/{_page_name(source)}" for _, _, source, _, _ in mine]
        lines += ["```", ""]
        written.append(_write(out / f"{kind}.md", lines))
    for stale in (out / "results").glob("*.md"):
        if stale not in written:
            stale.unlink()
    return written


def _json_entry(path: Path, scripts: dict[str, str]):
    stem = path.stem
    source = f"benchmarks/{path.parent.name}/{path.name}"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as problem:
        return (_kind(stem), stem, source, {},
                [f"This file could not be read: {_escape(str(problem))}."])
    provenance = {}
    if isinstance(data, dict):
        provenance = _provenance(data)
        data = {key: value for key, value in data.items()
                if key not in PROVENANCE and not (key in NESTED and isinstance(value, dict))}
    provenance["written by"] = _writer(path.name, scripts)
    body: list[str] = []
    notes = data.get("notes") if isinstance(data, dict) else None
    if isinstance(notes, list) and all(isinstance(note, str) for note in notes):
        data = {key: value for key, value in data.items() if key != "notes"}
        if notes:  # as the CSV files' comment lines: a list, not a table cell
            body += ["Notes recorded in the file:", ""]
            body += [f"- {_escape(' '.join(note.split()))}" for note in notes] + [""]
    _render(data, 2, body, "")
    return _kind(stem), stem, source, provenance, body


def _provenance(data: dict) -> dict:
    """The provenance keys of a results file: top-level, or in a nested provenance dict."""
    found = {}
    for holder in [data, *(data[k] for k in NESTED if isinstance(data.get(k), dict))]:
        for key in PROVENANCE:
            if key in holder and key not in found:
                found[key] = _provenance_text(holder[key])
    return found


def _provenance_text(value) -> str:
    """A provenance value as one line: versions {name: version}, a command as argv."""
    if isinstance(value, dict):
        return ", ".join(f"{name} {version}" for name, version in value.items())
    if isinstance(value, list):
        return " ".join(str(v) for v in value)
    return str(value)


def _csv_entry(path: Path, scripts: dict[str, str]):
    stem = path.stem
    source = f"benchmarks/{path.parent.name}/{path.name}"
    provenance = {"written by": _writer(path.name, scripts)}
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as problem:
        return _kind(stem), stem, source, provenance, [f"Unreadable: {_escape(str(problem))}."]
    comments = [line[1:].strip() for line in text.splitlines() if line.startswith("#")]
    for line in comments:  # "# key: value" or "# key = value" comment lines
        for sep in (":", "="):
            key, found, value = line.partition(sep)
            if found and key.strip() in PROVENANCE:
                provenance[key.strip()] = value.strip()
                break
    rows = list(csv.reader(io.StringIO("\n".join(
        line for line in text.splitlines() if line and not line.startswith("#")))))
    body: list[str] = []
    if comments:
        body += ["Notes recorded in the file:", ""]
        body += [f"- {_escape(line)}" for line in comments] + [""]
    if not rows:
        body.append("The file holds no rows.")
    elif len(text.encode()) > MAX_CSV_BYTES:
        body.append(f"{len(rows) - 1} rows with the columns "
                    f"{', '.join(f'`{c}`' for c in rows[0])}; too long to show here.")
    else:
        body += _table(rows[0], [[_number(value) for value in row] for row in rows[1:]])
    return _kind(stem), stem, source, provenance, body


def _render(value, level: int, lines: list[str], name: str) -> None:
    """Append Markdown for ``value`` with its sections at heading ``level``."""
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        lines += _records_table(value) + [""]
        return
    if not isinstance(value, dict):
        lines += [_cell(value), ""]
        return
    scalars = {k: v for k, v in value.items() if _is_scalar(v)}
    if scalars:
        lines += _table(["quantity", "value"], [[k, v] for k, v in scalars.items()]) + [""]
    for key, item in value.items():
        if key in scalars:
            continue
        title = f"{name}.{key}" if name and level > MAX_DEPTH else str(key)
        if level > MAX_DEPTH:
            flat = _flatten(item, str(key))
            lines += _table(["quantity", "value"], list(flat.items())) + [""]
            continue
        lines += [f"{'#' * level} {_escape(title)}", ""]
        if isinstance(item, dict) and item and all(
                isinstance(v, dict) and all(_is_scalar(x) for x in v.values())
                for v in item.values()):
            lines += _keyed_table(item) + [""]
        else:
            _render(item, level + 1, lines, str(key))


def _records_table(records: list[dict]) -> list[str]:
    flat = [_flatten(record, "") for record in records]
    columns: list[str] = []
    for record in flat:
        columns += [key for key in record if key not in columns]
    return _table(columns, [[record.get(c, "") for c in columns] for record in flat])


def _keyed_table(item: dict) -> list[str]:
    columns: list[str] = []
    for record in item.values():
        columns += [key for key in record if key not in columns]
    return _table([""] + columns, [[key] + [record.get(c, "") for c in columns]
                                   for key, record in item.items()])


def _flatten(value, prefix: str) -> dict:
    if isinstance(value, dict):
        flat = {}
        for key, item in value.items():
            flat.update(_flatten(item, f"{prefix}.{key}" if prefix else str(key)))
        return flat
    return {prefix or "value": value}


def _table(header, rows) -> list[str]:
    lines = ["| " + " | ".join(_escape(str(h)) for h in header) + " |",
             "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]
    return lines


def _is_scalar(value) -> bool:
    if isinstance(value, list):
        return all(not isinstance(v, (dict, list)) for v in value)
    return not isinstance(value, dict)


def _number(text: str):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _cell(value) -> str:
    if value is None or value == "":
        return "–"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value) or math.isinf(value):
            return str(value)
        return f"{value:.6g}"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        shown = ", ".join(_cell(v) for v in value[:MAX_LIST])
        more = f", … ({len(value)} entries)" if len(value) > MAX_LIST else ""
        return f"[{shown}{more}]" if value else "[]"
    if isinstance(value, dict):
        return _escape(json.dumps(value)[:MAX_STRING])
    text = " ".join(str(value).split())
    if len(text) > MAX_STRING:
        text = text[:MAX_STRING] + " …"
    return _escape(text)


def _escape(text: str) -> str:
    """Backslash-escape the Markdown (and MyST math) punctuation of a plain string."""
    special = set("\\`*_[]{}<>|$#~!")
    return "".join("\\" + ch if ch in special else ch for ch in text)


def _kind(stem: str) -> str:
    return "performance" if any(
        stem == p or (p.endswith("-") and stem.startswith(p)) for p in PERFORMANCE
    ) else "verification"


def _description(stem: str) -> str:
    if stem in DESCRIPTIONS:
        return DESCRIPTIONS[stem]
    for key, text in DESCRIPTIONS.items():
        if stem.startswith(key) and (key.endswith("-") or stem[len(key):len(key) + 1] in "_-"):
            return text
    return "A results file of the benchmarks."


def _page_name(source: str) -> str:
    folder, name = source.split("/")[-2:]
    return f"{folder}-{name.replace('.', '-')}"


def _scripts(benchmarks: Path | None) -> dict[str, str]:
    """The text of the scripts that write results files: benchmarks/ and its sibling studies/."""
    if benchmarks is None or not benchmarks.is_dir():
        return {}
    folders = [benchmarks, benchmarks.parent / "studies"]
    return {f"{folder.name}/{p.name}": p.read_text(encoding="utf-8", errors="replace")
            for folder in folders if folder.is_dir() for p in sorted(folder.glob("*.py"))}


def _writer(filename: str, scripts: dict[str, str]) -> str:
    """The benchmark scripts that name ``filename`` (or its f-string stem), if any."""
    found = [script for script, text in scripts.items() if filename in text]
    if not found and "-" in filename:
        prefix = filename.split("-")[0] + "-{"
        found = [script for script, text in scripts.items() if prefix in text]
    return ", ".join(found) if found else NOT_RECORDED


def _write(path: Path, lines: list[str]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "\n".join(lines).rstrip() + "\n"
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")
    return path
