"""Builds the installable add-on zip: addon/motion_align with its compiled module, without caches.

python scripts/make_addon_zip.py --out out/motion_align-0.1.0-linux-x64.zip

The zip holds every compiled module of the package folder (one per Python a supported Blender
embeds: 3.10, 3.11, 3.13); each Python loads the one whose suffix matches its own.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "addon" / "motion_align"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="zip file to write")
    args = parser.parse_args()
    modules = sorted(PACKAGE.glob("_native*.so"))
    if not modules:
        print(
            "make_addon_zip: no compiled module in addon/motion_align: run `make build`",
            file=sys.stderr,
        )
        return 1
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    count = 0
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for path in sorted(PACKAGE.rglob("*")):
            if path.is_dir() or "__pycache__" in path.parts or path.suffix == ".pyc":
                continue
            z.write(path, path.relative_to(PACKAGE.parent))
            count += 1
    names = ", ".join(m.name for m in modules)
    print(f"wrote {out} ({count} files, {out.stat().st_size // 1024} KiB, modules {names})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
