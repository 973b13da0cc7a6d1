"""`make bench`: runs every benchmark in one run and writes what they print into
docs/measurements.md (each section headed by what it measures; nothing copied by hand), and to
the terminal as it goes.

    python bench/run.py [--only NAME,NAME] [--out docs/measurements.md]

With --only, the named sections are measured again and replace theirs in the existing page (the
page names them and the date).
"""

from __future__ import annotations

import argparse
import datetime
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
BLENDER = os.environ.get("BLENDER", "blender")
CMU_131 = str(ROOT / "blend_samples" / "cmu_131_pair.blend")
HEADLESS = [BLENDER, "-b", CMU_131, "--python-exit-code", "1", "--python",
            str(ROOT / "tools" / "blender_align.py")]  # fmt: skip

#: (name, heading, command, keep a line): every benchmark, in the order the page lists them.
SECTIONS = [
    ("table1", "Table 1: every method's time and error (the paper's protocol)",
     [sys.executable, "bench/table1_times.py"], None),
    ("peers", "The DP against fdasrsf and dtaidistance", [sys.executable, "bench/peers.py"], None),
    ("stiffness", "Smooth where the truth is smooth: regularisers side by side",
     [sys.executable, "bench/stiffness.py"], None),
    ("contacts", "Contact timing: the feet's contacts through the warp, on every walk and dance",
     [sys.executable, "bench/contacts.py"], None),
    ("events", "Real labelled events: C3D gait trials of five people from four labs",
     [sys.executable, "bench/events.py"], None),
    ("invariance", "Turned and moved takes", [sys.executable, "bench/invariance.py"], None),
    ("problem", "Prepare once, solve many times", [sys.executable, "bench/problem.py"], None),
    ("scaling", "Long clips: time and memory against frame count",
     [sys.executable, "bench/scaling.py"], None),
    ("batch", "Many clips on all cores", [sys.executable, "bench/batch.py"], None),
    ("cross_rig", "Across rigs", [sys.executable, "bench/cross_rig.py"], None),
    ("transfer", "Motion transfer: a take performed by another skeleton",
     [sys.executable, "bench/transfer.py"], None),
    ("repeating", "Repeating motions: keyframes and the anchored DP",
     [sys.executable, "bench/repeating.py"], None),
    ("performers", "Two performers", [sys.executable, "bench/performers.py"], None),
    ("sync_points", "Sync points: two performers with 0, 1, 2 and 4 points",
     [sys.executable, "bench/sync_points.py"], None),
    ("group", "Group timing: many takes onto their common timing",
     [sys.executable, "bench/group.py"], None),
    ("partial", "Partial alignment: free ends and find()", [sys.executable, "bench/partial.py"],
     None),
    ("verdict", "The verdict's thresholds, on held-out captures", [sys.executable,
     "bench/verdict.py"], None),
    ("library", "A mocap library at scale (threads and a Dask LocalCluster)",
     [sys.executable, "bench/library.py"],
     lambda line: not line.startswith(("20", "distributed.", "INFO"))),
    ("blender_sampling", "Blender: sampling without frame_set (Debian's 3.4)",
     [BLENDER, "-b", "--python", "bench/blender_sampling.py"],
     lambda line: line.startswith((" ", "Blender ", "|"))),
    ("blender_resolve", "Blender: re-solving after a sync point moved (Debian's 3.4)",
     [BLENDER, "-b", "--python", "bench/blender_resolve.py"],
     lambda line: line.startswith(("|", "Blender ", "last"))),
    ("blender_sampling_bpy", "Blender: sampling without frame_set (bpy 5.0)",
     [str(ROOT / ".venv-bpy50" / "bin" / "python"), "bench/blender_sampling.py"],
     lambda line: line.startswith((" ", "Blender ", "|"))),
    ("headless", "Blender (headless): the 1247-frame CMU 131 take against the 994-frame one",
     None, lambda line: line.startswith("aligned")),
]  # fmt: skip


def run(command: list[str], keep) -> str:
    done = subprocess.run(
        command, cwd=ROOT, capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=str(
            ROOT / "addon"))
    )  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stdout}\n{done.stderr}")
    lines = done.stdout.splitlines()
    return "\n".join(line for line in lines if keep is None or keep(line))


def headless() -> str:
    out = []
    for extra in ([], ["--", "--retime", "remap"], ["--", "--retime", "time_curve"]):
        out.append(run(HEADLESS + extra, lambda line: line.startswith("aligned")))
    return "\n\n".join(out)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", default="", help="comma-separated section names")
    p.add_argument("--out", default=str(ROOT / "docs" / "measurements.md"))
    args = p.parse_args()
    only = {s for s in args.only.split(",") if s}
    parts = [
        "# Measurements",
        "",
        f"Written by `make bench` (bench/run.py) on {datetime.date.today().isoformat()}, every "
        "table from one run on this machine. The machines are shared and noisy: ratios within "
        "one run are what to read. Each section names the script that measured it.",
    ]
    for name, heading, command, keep in SECTIONS:
        if only and name not in only:
            continue
        print(f"== {heading}", flush=True)
        text = headless() if command is None else run(command, keep)
        print(text, flush=True)
        script = "tools/blender_align.py" if command is None else command[-1]
        parts += ["", f"## {heading}", "", f"`{script}`", "", text.strip()]
    out = pathlib.Path(args.out)
    if not only:
        out.write_text("\n".join(parts) + "\n", encoding="utf-8")
        print(f"\nwrote {args.out}")
    elif out.exists():  # re-measured sections replace theirs in the page, which says so
        page = out.read_text(encoding="utf-8")
        for name, heading, *_ in SECTIONS:
            if name not in only:
                continue
            i = parts.index(f"## {heading}")
            new = "\n" + "\n".join(parts[i : i + 5]) + "\n"
            start = page.find(f"\n## {heading}\n")
            if start < 0:  # a new section: before the first later one the page has
                later = [h for n, h, *_ in SECTIONS[[s[0] for s in SECTIONS].index(name) + 1 :]]
                places = [page.find(f"\n## {h}\n") for h in later]
                start = min([q for q in places if q >= 0], default=len(page.rstrip("\n")))
                page = page[:start] + new + page[start:]
                continue
            end = page.find("\n## ", start + 1)
            page = page[:start] + new + (page[end:] if end >= 0 else "")
        # One line per date: the sections re-measured that day, with those of earlier runs.
        date = datetime.date.today().isoformat()
        today = f"Sections re-measured on {date} (bench/run.py --only): "
        lines = page.splitlines()
        kept = [line for line in lines if line.startswith(today)]
        names = set(only) | {n for line in kept for n in line[len(today) :].rstrip(".").split(", ")}
        lines = [line for line in lines if not line.startswith(today)]
        earlier = [k for k, line in enumerate(lines) if line.startswith("Sections re-measured")]
        lines.insert(earlier[-1] + 1 if earlier else 3, f"{today}{', '.join(sorted(names))}.")
        out.write_text("\n".join(lines) + "\n", encoding="utf-8")
        print(f"\nupdated {args.out}: {', '.join(sorted(only))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
