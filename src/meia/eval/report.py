"""The pipeline's ``report.html``: one self-contained page a person opens to see what the robot did.

`write_html` turns the pipeline's summary and round records (the format of `meia.eval.pipeline`,
issue 12's contract C) into ``out_dir/report.html``:

* a header with the model that produced the run (``builtin`` is said to be the built-in offline
  reasoner, never called an LLM) and the metrics: ESR beside the paper's 95 %, the rounds, and per
  round its seconds, path length, model calls and tokens; the failures named;
* the floor plan with every round's robot trajectory and the guests drawn on it (inline SVG over the
  floor-plan PNG; the PNG is embedded once and re-used by each round's own plan);
* per round: the group, its wish and the chosen table, the dialogue as a chat transcript (robot
  left, guests right), the plans with each step's result (ok / failed and the reason), the camera
  frames of the round and the failures.

Self-contained: every image is a base64 ``data:`` URI, the CSS is inline, there is no script and
no external URL. All text from the records (guest and model text is untrusted) is escaped with
`html.escape`. A frame file that is missing, outside ``out_dir`` or not an image is replaced by a
visible note, never a broken image.

World ``(x, y)`` to floor-plan pixels: `plan_meta` reads the grid of the robot's own image memory
(`meia.perception.image_memory`), whose saved floor plans are flipped so world +y points up; see
`world_to_pixel`.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path

from meia.errors import BadInput

REPORT_FILE = "report.html"
PAPER_ESR = 0.95
"""The paper's pipeline figure (ESR over 20 rounds, GPT-4V)."""
LABELED_PLAN_SCALE = 2
"""Pixels per grid cell of ``floor_plan_labeled.png`` (`MultimodalMemory.save`)."""
MAX_FRAME_WIDTH = 480
"""Camera frames wider than this are scaled down before embedding (keeps the page light)."""
ROUND_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#e377c2", "#8c564b",
                 "#bcbd22", "#7f7f7f")
GUEST_COLOURS = ("#fde2c8", "#d8f0d2", "#f6d3e6", "#fff1b8", "#d9e1fb", "#e8dcf5")


# --- floor-plan geometry ------------------------------------------------------------------


def plan_meta(source, scale: int = LABELED_PLAN_SCALE) -> dict:
    """The floor plan's geometry for `write_html`: which world rectangle the PNG shows.

    Args:
        source: a `MultimodalMemory`, its `EnvironmentalImageMemory`, or a saved memory directory
            (or its ``memory.json``).
        scale: pixels per grid cell of the PNG that will be drawn on (2 for ``floor_plan_labeled.png``,
            1 for ``floor_plan.png``). Only the expected size depends on it: `write_html` maps with the
            actual image's size, so either PNG of the same memory works.

    Returns:
        ``{"bounds": [x_min, x_max, y_min, y_max], "resolution", "scale", "image_size": [w, h],
        "origin": [x0, y0], "shape": [rows, cols]}``: ``bounds`` is the world area the whole image
        covers (image left edge x_min, top edge y_max).
    """
    origin, shape, res = _grid_of(source)
    s = max(1, int(scale))
    rows, cols = int(shape[0]), int(shape[1])
    x0, y0 = float(origin[0]), float(origin[1])
    return {"bounds": [x0, x0 + cols * res, y0, y0 + rows * res], "resolution": res, "scale": s,
            "image_size": [cols * s, rows * s], "origin": [x0, y0], "shape": [rows, cols]}


def _grid_of(source) -> tuple[tuple[float, float], tuple[int, int], float]:
    if isinstance(source, (str, Path)):
        p = Path(source)
        p = p / "memory.json" if p.is_dir() else p
        try:
            info = json.loads(p.read_text())["image"]
            return tuple(info["origin"]), tuple(info["shape"]), float(info["config"]["resolution"])
        except FileNotFoundError:
            raise BadInput(f"memory file not found: {p}") from None
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
            raise BadInput(f"{p}: no image-memory grid in it ({type(exc).__name__}: {exc})") from None
    image = getattr(source, "image", source)  # a MultimodalMemory or its image memory
    try:
        return tuple(image.origin), tuple(image.shape), float(image.resolution)
    except AttributeError:
        raise BadInput(f"plan_meta needs a memory, an image memory or a memory folder, got {type(source).__name__}") from None


def world_to_pixel(meta: dict, xy, image_size=None) -> list[tuple[float, float]]:
    """World ``(x, y)`` points to ``(u, v)`` pixels of the floor plan (v down, world +y up).

    ``image_size`` ``(w, h)`` is the drawn image's size (default: ``meta["image_size"]``).
    """
    x0, x1, y0, y1 = (float(v) for v in meta["bounds"])
    w, h = image_size or meta["image_size"]
    return [((float(x) - x0) / (x1 - x0) * w, (y1 - float(y)) / (y1 - y0) * h) for x, y in xy]


def _check_meta(meta) -> dict:
    try:
        b = [float(v) for v in meta["bounds"]]
        w, h = (int(v) for v in meta["image_size"])
        if len(b) != 4 or not (b[0] < b[1] and b[2] < b[3]) or w <= 0 or h <= 0:
            raise ValueError("empty area")
    except (KeyError, TypeError, ValueError) as exc:
        raise BadInput(f"plan_meta needs bounds [x_min, x_max, y_min, y_max] and image_size [w, h] "
                       f"(use meia.eval.report.plan_meta): {type(exc).__name__}: {exc}") from None
    return {**meta, "bounds": b, "image_size": [w, h]}


# --- images -------------------------------------------------------------------------------


def _png_data_uri(img) -> str:
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _load_plan(floor_plan, meta: dict):
    from PIL import Image, UnidentifiedImageError

    p = Path(floor_plan)
    try:
        with Image.open(p) as im:
            img = im.convert("RGB")
    except FileNotFoundError:
        raise BadInput(f"floor plan not found: {p}") from None
    except (OSError, UnidentifiedImageError) as exc:
        raise BadInput(f"cannot read floor plan {p}: {type(exc).__name__}: {exc}") from None
    w, h = meta["image_size"]
    if abs(img.width / img.height - w / h) > 0.02 * (w / h):
        raise BadInput(f"floor plan {p} is {img.width}x{img.height} px but plan_meta describes a "
                       f"{w}x{h} image: not the same memory's floor plan")
    return img


def _frame_figure(out_dir: Path, name) -> str:
    """One camera frame as an embedded PNG, or a visible note when it cannot be shown."""
    from PIL import Image, UnidentifiedImageError

    label = html.escape(str(name))
    note = None
    if not isinstance(name, str) or not name.strip():
        note = "not a file name"
    else:
        path = (out_dir / name).resolve()
        if not path.is_relative_to(out_dir.resolve()):
            note = "outside the output folder, not shown"
        elif not path.is_file():
            note = "file missing"
        else:
            try:
                with Image.open(path) as im:
                    img = im.convert("RGB")
            except (OSError, UnidentifiedImageError):
                note = "not a readable image"
    if note:
        return f'<figure class="frame missing"><div class="nofile">frame not shown: {note}</div><figcaption>{label}</figcaption></figure>'
    if img.width > MAX_FRAME_WIDTH:
        img = img.resize((MAX_FRAME_WIDTH, max(1, round(img.height * MAX_FRAME_WIDTH / img.width))), Image.BILINEAR)
    return (f'<figure class="frame"><img src="{_png_data_uri(img)}" alt="{label}" width="{img.width}" '
            f'height="{img.height}"><figcaption>{label}</figcaption></figure>')


# --- drawing on the plan ------------------------------------------------------------------


def _points(raw) -> tuple[list[tuple[float, float]], int]:
    """Finite ``(x, y)`` pairs of a trajectory, and how many entries were not such pairs."""
    pts, bad = [], 0
    for p in raw or []:
        try:
            x, y = float(p[0]), float(p[1])
        except (TypeError, ValueError, IndexError):
            bad += 1
            continue
        if math.isfinite(x) and math.isfinite(y):
            pts.append((x, y))
        else:
            bad += 1
    return pts, bad


def _guests(raw) -> tuple[list[tuple[str, float, float]], int]:
    out, bad = [], 0
    for g in raw or []:
        try:
            name, x, y = str(g[0]), float(g[1]), float(g[2])
        except (TypeError, ValueError, IndexError):
            bad += 1
            continue
        if math.isfinite(x) and math.isfinite(y):
            out.append((name, x, y))
        else:
            bad += 1
    return out, bad


def _overlay(meta, size, traj, guests, colour, px_per_m) -> str:
    """SVG elements of one round: the trajectory (start dot, end square) and the guests."""
    e = html.escape
    parts = []
    lw = max(2.0, 0.07 * px_per_m)
    if traj:
        uv = world_to_pixel(meta, traj, size)
        pts = " ".join(f"{u:.1f},{v:.1f}" for u, v in uv)
        parts.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="{lw:.1f}" '
                     f'stroke-linejoin="round" stroke-linecap="round" opacity="0.9"/>')
        (su, sv), (eu, ev) = uv[0], uv[-1]
        r = 2.2 * lw
        parts.append(f'<circle cx="{su:.1f}" cy="{sv:.1f}" r="{r:.1f}" fill="#fff" stroke="{colour}" stroke-width="{lw:.1f}"/>')
        parts.append(f'<rect x="{eu - r:.1f}" y="{ev - r:.1f}" width="{2 * r:.1f}" height="{2 * r:.1f}" '
                     f'fill="{colour}" stroke="#fff" stroke-width="{lw / 2:.1f}"/>')
    fs = max(10.0, 0.32 * px_per_m)
    for name, x, y in guests:
        (u, v), = world_to_pixel(meta, [(x, y)], size)
        r = max(4.0, 0.22 * px_per_m)
        parts.append(f'<circle class="guest" cx="{u:.1f}" cy="{v:.1f}" r="{r:.1f}" fill="#ffd34d" '
                     f'stroke="{colour}" stroke-width="{lw:.1f}"><title>{e(name)}</title></circle>')
        parts.append(f'<text x="{u + r + 2:.1f}" y="{v + fs / 3:.1f}" font-size="{fs:.1f}" class="plantext">{e(name)}</text>')
    return "\n".join(parts)


def _plan_svg(meta, size, layers, *, embed: str | None, legend: list | None) -> str:
    """An SVG of the floor plan with ``layers`` drawn over it; ``embed`` holds the PNG's data URI on
    the first plan (id ``floorplan``), later plans re-use it with ``<use>``."""
    w, h = size
    base = (f'<image id="floorplan" href="{embed}" x="0" y="0" width="{w}" height="{h}"/>' if embed
            else '<use href="#floorplan"/>')
    body = "\n".join(layers)
    svg = (f'<svg class="plan" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" '
           f'aria-label="floor plan">{base}\n{body}</svg>')
    return svg + (_legend(legend) if legend else "")


def _legend(rounds_colours: list[tuple[str, str]]) -> str:
    items = "".join(f'<span class="key"><span class="swatch" style="background:{c}"></span>{html.escape(t)}</span>'
                    for t, c in rounds_colours)
    return (f'<div class="legend">{items}<span class="key"><span class="dot"></span>guest</span>'
            '<span class="key">&#9675; start &#9632; end of the robot\'s path</span></div>')


# --- page parts ---------------------------------------------------------------------------


def _fmt(v, digits: int = 1) -> str:
    if v is None or v == "":
        return "&mdash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return html.escape(str(v))


def _ratio(a, b) -> str:
    return "&mdash;" if b in (None, 0) and a in (None, 0) else f"{_fmt(a)}/{_fmt(b)}"


def _model_line(model: str) -> str:
    if model == "builtin":
        return ('<code>builtin</code>: the built-in offline reasoner (rule-based roles over the robot\'s memory '
                'and views; no language model)')
    return f"<code>{html.escape(model)}</code>"


def _chat(turns) -> str:
    if not turns:
        return '<p class="note">no dialogue recorded</p>'
    colours: dict[str, str] = {}
    out = []
    for t in turns:
        if not isinstance(t, dict):
            continue
        who = str(t.get("speaker") or "?")
        robot = who == "robot"
        if not robot and who not in colours:
            colours[who] = GUEST_COLOURS[len(colours) % len(GUEST_COLOURS)]
        style = "" if robot else f' style="background:{colours[who]}"'
        ts = t.get("t")
        stamp = f'<span class="t">{_fmt(float(ts))} s</span>' if isinstance(ts, (int, float)) and not isinstance(ts, bool) else ""
        out.append(f'<div class="msg {"robot" if robot else "guest"}"><div class="who">{html.escape(who)}{stamp}</div>'
                   f'<div class="bubble"{style}>{html.escape(str(t.get("text") or ""))}</div></div>')
    return '<div class="chat">' + "\n".join(out) + "</div>"


def _plans(plans) -> str:
    if not plans:
        return '<p class="note">no plan</p>'
    out = []
    for k, p in enumerate(plans, 1):
        if not isinstance(p, dict):
            continue
        rows = []
        for i, s in enumerate(p.get("steps") or []):
            if not isinstance(s, dict):
                continue
            ok = s.get("ok")
            res = '<span class="ok">&#10003; ok</span>' if ok else ('<span class="bad">&#10007; failed</span>' if ok is False else "&mdash;")
            args = s.get("args")
            args = json.dumps(args, ensure_ascii=False, sort_keys=True) if isinstance(args, (dict, list)) else ("" if args is None else str(args))
            rows.append(f"<tr><td>{i}</td><td><code>{html.escape(str(s.get('skill') or ''))}</code></td>"
                        f"<td><code>{html.escape(args)}</code></td><td>{res}</td><td>{html.escape(str(s.get('reason') or ''))}</td></tr>")
        table = ('<table class="steps"><tr><th>#</th><th>skill</th><th>args</th><th>result</th><th>reason</th></tr>'
                 + "".join(rows) + "</table>") if rows else '<p class="note">no steps</p>'
        err = f'<p class="bad">plan error: {html.escape(str(p["error"]))}</p>' if p.get("error") else ""
        out.append(f'<div class="plan-block"><div class="request">Plan {k}: {html.escape(str(p.get("request") or ""))}</div>{table}{err}</div>')
    return "\n".join(out)


def _answers(answers) -> str:
    """The spatial questions and what the robot answered (records may carry ``answers``)."""
    rows = []
    for a in answers or []:
        if not isinstance(a, dict):
            continue
        q, ans = a.get("question"), a.get("answer")
        q = q.get("text") if isinstance(q, dict) else q
        said = ans.get("text") if isinstance(ans, dict) else ans
        target = ans.get("target") if isinstance(ans, dict) else None
        rows.append(f"<tr><td>{html.escape(str(a.get('asker') or ''))}</td><td>{html.escape(str(q or ''))}</td>"
                    f"<td>{html.escape(str(said or ''))}</td><td>{_fmt(target)}</td>"
                    f"<td>{html.escape(str(a.get('error') or ''))}</td></tr>")
    if not rows:
        return ""
    return ('<h3>Questions about the space</h3><table class="answers"><tr><th>asked by</th><th>question</th>'
            '<th>the robot said</th><th>target</th><th>error</th></tr>' + "".join(rows) + "</table>")


def _notes(notes) -> str:
    if not notes:
        return ""
    return '<h3>Notes</h3><ul class="notes">' + "".join(f"<li>{html.escape(str(n))}</li>" for n in notes) + "</ul>"


def _failures(fails) -> str:
    if not fails:
        return '<p class="ok">no failures</p>'
    return '<ul class="failures">' + "".join(f"<li>{html.escape(str(f))}</li>" for f in fails) + "</ul>"


def _summary_extras(summary: dict) -> str:
    """Scalar entries of the summary the header does not show already (one level of nesting)."""
    shown = {"model", "esr", "rounds", "per_round", "results", "speech", "report", "out", "benchmark", "split"}
    rows = []
    for k, v in summary.items():
        if k in shown:
            continue
        if isinstance(v, dict):
            rows += [(f"{k}.{k2}", v2) for k2, v2 in v.items() if isinstance(v2, (int, float, str, bool)) or v2 is None]
        elif isinstance(v, (int, float, str, bool)):
            rows.append((k, v))
    if not rows:
        return ""
    return '<table class="kv">' + "".join(f"<tr><th>{html.escape(str(k))}</th><td>{_fmt(v, 3)}</td></tr>" for k, v in rows) + "</table>"


CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;margin:0;background:#f4f5f7;color:#1d2330}
main{max-width:1100px;margin:0 auto;padding:20px 24px 60px}
h1{margin:0 0 4px;font-size:26px} h2{margin:28px 0 10px;font-size:20px} h3{margin:18px 0 8px;font-size:16px}
section,.card{background:#fff;border-radius:10px;box-shadow:0 1px 3px rgba(0,0,0,.12);padding:14px 18px;margin:14px 0}
.metrics{display:flex;flex-wrap:wrap;gap:12px}.metric{background:#eef3fb;border-radius:8px;padding:8px 14px;min-width:120px}
.metric .v{font-size:24px;font-weight:700}.metric .k{font-size:12px;color:#555}
table{border-collapse:collapse;font-size:13px;margin:6px 0}th,td{border-bottom:1px solid #e3e6ea;padding:4px 8px;text-align:left;vertical-align:top}
th{background:#f0f2f5}.kv th{font-weight:600}
.ok{color:#17803d;font-weight:600}.bad{color:#c0262d;font-weight:600}
tr.fail td:first-child{border-left:4px solid #c0262d}tr.pass td:first-child{border-left:4px solid #17803d}
svg.plan{width:100%;height:auto;max-width:900px;display:block;border-radius:6px;background:#1b1e24;image-rendering:pixelated}
.plantext{fill:#fff;stroke:#000;stroke-width:3px;paint-order:stroke;font-weight:700;font-family:sans-serif}
section[id] svg.plan{max-width:640px}
.legend{font-size:13px;margin:6px 0;display:flex;flex-wrap:wrap;gap:14px}.swatch{display:inline-block;width:22px;height:5px;margin-right:5px;vertical-align:middle}
.dot{display:inline-block;width:11px;height:11px;border-radius:50%;background:#ffd34d;border:1px solid #555;margin-right:5px;vertical-align:middle}
.facts{display:grid;grid-template-columns:repeat(auto-fill,minmax(210px,1fr));gap:4px 16px;font-size:14px}
.facts b{color:#555;font-weight:600}
.chat{display:flex;flex-direction:column;gap:8px;max-width:760px}
.msg{display:flex;flex-direction:column;max-width:75%}.msg.robot{align-self:flex-start}.msg.guest{align-self:flex-end;align-items:flex-end}
.who{font-size:11px;color:#666;margin:0 6px 2px}.who .t{margin-left:6px;color:#999}
.bubble{padding:8px 12px;border-radius:14px;white-space:pre-wrap;word-wrap:break-word;font-size:14px;line-height:1.35}
.robot .bubble{background:#2f6fdb;color:#fff;border-bottom-left-radius:4px}.guest .bubble{background:#e5e7eb;border-bottom-right-radius:4px}
.plan-block{margin:8px 0}.request{font-weight:600;font-size:14px}
.frames{display:flex;flex-wrap:wrap;gap:10px}.frame{margin:0}.frame img{display:block;max-width:320px;height:auto;border-radius:4px}
.frame figcaption{font-size:11px;color:#555;max-width:320px;word-break:break-all}
.nofile{width:240px;height:80px;display:flex;align-items:center;justify-content:center;text-align:center;background:#fff4e5;
 border:2px dashed #d98a00;color:#8a5300;font-size:13px;border-radius:4px}
.note{color:#8a5300;font-style:italic;font-size:13px}.failures li{color:#c0262d}
.badge{display:inline-block;padding:2px 10px;border-radius:10px;color:#fff;font-size:13px;margin-left:8px;vertical-align:middle}
.badge.pass{background:#17803d}.badge.fail{background:#c0262d}
"""


def write_html(out_dir, summary: dict, rounds: list[dict], floor_plan, plan_meta: dict) -> Path:
    """Write ``out_dir/report.html`` from the pipeline's summary and round records; returns its path.

    Args:
        out_dir: the run's output folder; the rounds' ``frames`` are file names relative to it.
        summary: the run's summary (``model``, ``esr``, and any other scalar entries, shown as given).
        rounds: round records in `meia.eval.pipeline`'s format (``round``, ``id``, ``success``, ``group``,
            ``table``, ``dialogue``, ``plans``, ``trajectory``, ``guests_xy``, ``frames``, ...;
            ``answers``, ``notes`` and a plan's ``error`` are shown when present).
        floor_plan: the floor-plan PNG to draw on (``floor_plan_labeled.png`` of the saved memory).
        plan_meta: its geometry, from `plan_meta`.

    Raises:
        BadInput: a missing or unreadable floor plan, ``plan_meta`` without bounds or image size or
            not matching the image, ``rounds`` not a list of records.
    """
    out_dir = Path(out_dir)
    if not isinstance(summary, dict):
        raise BadInput(f"report summary must be a mapping, got {type(summary).__name__}")
    if not isinstance(rounds, list) or not all(isinstance(r, dict) for r in rounds):
        raise BadInput("report rounds must be a list of round records (mappings)")
    meta = _check_meta(plan_meta)
    plan = _load_plan(floor_plan, meta)
    size = (plan.width, plan.height)
    px_per_m = plan.width / (meta["bounds"][1] - meta["bounds"][0])
    out_dir.mkdir(parents=True, exist_ok=True)

    model = str(summary.get("model") or "unknown")
    n = len(rounds)
    wins = sum(bool(r.get("success")) for r in rounds)
    esr = summary.get("esr")
    esr = float(esr) if isinstance(esr, (int, float)) and not isinstance(esr, bool) else (wins / n if n else 0.0)

    def total(key):
        vals = [r.get(key) for r in rounds if isinstance(r.get(key), (int, float)) and not isinstance(r.get(key), bool)]
        return sum(vals) if vals else None

    tokens = total("tokens")
    metrics = [("ESR", f"{esr * 100:.0f}%", f"paper (GPT-4V): {PAPER_ESR * 100:.0f}%"),
               ("rounds", f"{wins}/{n}", "successful / run"),
               ("seconds", _fmt(total("seconds")), "all rounds"),
               ("path", f"{_fmt(total('path_m'))} m", "driven in the rounds"),
               ("model calls", _fmt(total("model_calls")), "all rounds"),
               ("tokens", _fmt(tokens), "all rounds")]
    cards = "".join(f'<div class="metric"><div class="v">{v}</div><div class="k">{html.escape(k)}<br>{html.escape(sub)}</div></div>'
                    for k, v, sub in metrics)

    rows = []
    for k, r in enumerate(rounds, 1):
        ok = bool(r.get("success"))
        rid = html.escape(str(r.get("id") or r.get("round") or k))
        rows.append(f'<tr class="{"pass" if ok else "fail"}"><td><a href="#round-{k}">{_fmt(r.get("round", k))}</a></td><td>{rid}</td>'
                    f'<td>{"<span class=ok>success</span>" if ok else "<span class=bad>failure</span>"}</td>'
                    f'<td>{len(r.get("group") or [])}</td><td>{_fmt(r.get("wish"))}</td><td>{_fmt(r.get("table"))}</td>'
                    f'<td>{_fmt(r.get("seated_ok"))}</td><td>{_ratio(r.get("needs_met"), r.get("needs_total"))}</td>'
                    f'<td>{_ratio(r.get("questions_correct"), r.get("questions_total"))}</td>'
                    f'<td>{_ratio(r.get("anomalies_handled"), r.get("anomalies_total"))}</td>'
                    f'<td>{_fmt(r.get("seconds"))}</td><td>{_fmt(r.get("path_m"))}</td><td>{_fmt(r.get("model_calls"))}</td>'
                    f'<td>{_fmt(r.get("tokens"))}</td></tr>')
    per_round = ('<table class="rounds"><tr><th>round</th><th>id</th><th>result</th><th>guests</th><th>wish</th><th>table</th>'
                 '<th>seated</th><th>needs</th><th>questions</th><th>anomalies</th><th>seconds</th><th>path m</th>'
                 '<th>model calls</th><th>tokens</th></tr>' + "".join(rows) + "</table>")
    all_fails = [(r.get("id") or r.get("round") or k, f) for k, r in enumerate(rounds, 1) for f in (r.get("failures") or [])]
    fails_html = ('<p class="ok">no failures</p>' if not all_fails else '<ul class="failures">' + "".join(
        f"<li><b>{html.escape(str(i))}</b>: {html.escape(str(f))}</li>" for i, f in all_fails) + "</ul>")

    layers, legend, sections = [], [], []
    for k, r in enumerate(rounds, 1):
        colour = ROUND_COLOURS[(k - 1) % len(ROUND_COLOURS)]
        traj, bad_t = _points(r.get("trajectory"))
        guests, bad_g = _guests(r.get("guests_xy"))
        layer = _overlay(meta, size, traj, guests, colour, px_per_m)
        layers.append(f'<g class="round-layer">{layer}</g>')
        label = f"round {r.get('round', k)}" + (f" ({r.get('id')})" if r.get("id") else "")
        legend.append((label, colour))
        notes = []
        if bad_t:
            notes.append(f"{bad_t} trajectory point(s) were not finite x, y and are not drawn")
        if bad_g:
            notes.append(f"{bad_g} guest position(s) were not name, x, y and are not drawn")
        if not traj:
            notes.append("no trajectory recorded")
        notes_html = "".join(f'<p class="note">{html.escape(t)}</p>' for t in notes)
        group = r.get("group") or []
        facts = [("group", _fmt(", ".join(str(g) for g in group) or None)), ("guests", str(len(group))),
                 ("wish", _fmt(r.get("wish"))), ("table", _fmt(r.get("table"))),
                 ("seated at a suitable table", _fmt(r.get("seated_ok"))),
                 ("needs met", _ratio(r.get("needs_met"), r.get("needs_total"))),
                 ("questions answered correctly", _ratio(r.get("questions_correct"), r.get("questions_total"))),
                 ("anomalies handled", _ratio(r.get("anomalies_handled"), r.get("anomalies_total"))),
                 ("split", _fmt(r.get("split"))), ("seconds", _fmt(r.get("seconds"))), ("path (m)", _fmt(r.get("path_m"))),
                 ("model calls", _fmt(r.get("model_calls"))), ("tokens", _fmt(r.get("tokens")))]
        facts_html = "".join(f"<div><b>{html.escape(a)}:</b> {b}</div>" for a, b in facts)
        frames = r.get("frames") or []
        frames_html = ('<div class="frames">' + "".join(_frame_figure(out_dir, f) for f in frames) + "</div>"
                       if frames else '<p class="note">no camera frames recorded</p>')
        ok = bool(r.get("success"))
        sections.append(
            f'<section id="round-{k}"><h2>Round {_fmt(r.get("round", k))} &middot; {html.escape(str(r.get("id") or ""))}'
            f'<span class="badge {"pass" if ok else "fail"}">{"success" if ok else "failure"}</span></h2>'
            f'<div class="facts">{facts_html}</div>'
            f'<h3>Failures</h3>{_failures(r.get("failures"))}'
            f'<h3>The robot\'s path and the guests</h3>{_plan_svg(meta, size, [layer], embed=None, legend=None)}{notes_html}'
            f'<h3>Dialogue</h3>{_chat(r.get("dialogue"))}'
            f'{_answers(r.get("answers"))}'
            f'<h3>Plans and step results</h3>{_plans(r.get("plans"))}{_notes(r.get("notes"))}'
            f'<h3>Camera frames</h3>{frames_html}</section>')

    overview = _plan_svg(meta, size, layers, embed=_png_data_uri(plan), legend=legend)
    title = "MEIA cafe pipeline report"
    bench = " &middot; ".join(html.escape(str(summary[k])) for k in ("benchmark", "split") if summary.get(k))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title><style>{CSS}</style></head>
<body><main>
<header class="card"><h1>{title}</h1>
<p>Model: {_model_line(model)}{(" &middot; " + bench) if bench else ""}</p>
<div class="metrics">{cards}</div>{_summary_extras(summary)}</header>
<section><h2>Rounds</h2>{per_round}<h3>Failures</h3>{fails_html}</section>
<section><h2>Floor plan: the robot's paths and the guests</h2>{overview}</section>
{"".join(sections)}
</main></body></html>
"""
    path = out_dir / REPORT_FILE
    path.write_text(page, encoding="utf-8")
    return path
