"""Loads the compiled core, ``motion_align._native``, with a message that says what to do.

The add-on carries one module per Python that a supported Blender embeds (Python picks the one
whose suffix matches, e.g. ``_native.cpython-313-x86_64-linux-gnu.so``); when none matches, the
message names this Python, the module it needs and the Blender versions the modules present
serve.
"""

from __future__ import annotations

import os
import re
import sys
import sysconfig

#: The Blender versions whose Python each module's tag serves (official Linux builds).
BLENDERS_BY_PYTHON: dict[str, str] = {
    "3.10": "Blender 3.4 to 4.0",
    "3.11": "Blender 4.1 to 5.0, and Debian's Blender 3.4",
    "3.13": "Blender 5.1 and newer",
}


def supported_blenders(module_names: list[str]) -> list[str]:
    """'Python 3.13 (Blender 5.1 and newer)' for each compiled module file name given."""
    out = []
    for name in module_names:
        match = re.match(r"_native\.cpython-3(\d+)", name)
        if match:
            version = f"3.{match.group(1)}"
            out.append(f"Python {version} ({BLENDERS_BY_PYTHON.get(version, 'no Blender known')})")
    return out


def missing_module_message(error: Exception, folder: str) -> str:
    """What to tell a user whose Python finds no loadable compiled module in `folder`."""
    built = sorted(f for f in os.listdir(folder) if f.startswith("_native"))
    wanted = "_native" + (sysconfig.get_config_var("EXT_SUFFIX") or ".so")
    serves = supported_blenders(built)
    found = ", ".join(built) if built else "no compiled module at all"
    supports = "This copy of the add-on supports " + "; ".join(serves) + ". " if serves else ""
    return (
        f"motion_align: the compiled module could not be loaded ({error}). This Python is "
        f"{sys.version.split()[0]} and needs {wanted}; the add-on folder has {found}. "
        f"{supports}Install the add-on zip that carries a module for this Blender's Python, "
        "or build one for it in the project (`make build`, README)."
    )


try:
    from .. import _native
except ImportError as exc:  # exercised only on a broken or mismatched install
    _folder = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    raise ImportError(missing_module_message(exc, _folder)) from exc

__all__ = ["BLENDERS_BY_PYTHON", "_native", "missing_module_message", "supported_blenders"]
