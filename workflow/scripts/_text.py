"""The text helpers the tables, figures and report share: numbers as they print them, HTML escaping, label
matching, the folders (captions, the paper's tables, the templates) that Snakemake's source cache may leave without
files, and the Jinja2 environment of the HTML templates (reports/templates/), with these helpers as its filters."""

from __future__ import annotations

import csv
import html
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from _script import REPO

MINUS = "\u2212"
PAPER_SHORT = "Karjalainen &amp; Salo (2004)"
NOT_MEASURED = '<span class="na">–</span>'


def finite(x: Any) -> bool:
    """Whether x is a finite number (None, text and NaN are not)."""
    try:
        return x is not None and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def num(x: Any) -> float:
    """A float, NaN for anything missing."""
    return float(x) if finite(x) else math.nan


def is_number(text: Any) -> bool:
    try:
        float(text)
    except (TypeError, ValueError):
        return False
    return True


def esc(text: Any) -> str:
    return html.escape(str(text), quote=True)


def sig(x: Any, digits: int = 3) -> str:
    """`digits` significant digits, without an exponent for ordinary magnitudes; '–' for what is not a number."""
    if not finite(x):
        return "–"
    x = float(x)
    if x == 0:
        return "0"
    decimals = max(0, digits - 1 - int(math.floor(math.log10(abs(x)))))
    return f"{x:.{digits - 1}e}" if decimals > 8 else f"{x:.{decimals}f}"


def sci(x: Any, digits: int = 2) -> str:
    """x as m×10^e with `digits` significant digits (errors and counts over many decades); 0 stays 0."""
    if not finite(x):
        return NOT_MEASURED
    if float(x) == 0:
        return "0"
    mantissa, exponent = f"{float(x):.{digits - 1}e}".split("e")
    return f"{mantissa}×10<sup>{int(exponent)}</sup>".replace("-", MINUS)


def signed(x: float, decimals: int = 0) -> str:
    """+1,000 / −1,000 / ±0, with a true minus sign."""
    return ("+" if x > 0 else MINUS if x < 0 else "±") + f"{abs(x):,.{decimals}f}"


def fmt_km(x: Any) -> str:
    """140000 -> '140,000'; '' for what is not a number."""
    return f"{float(x):,.0f}" if finite(x) else ""


def fmt_signed_km(x: Any) -> str:
    return signed(float(x)) if finite(x) else ""


def pm(mean: Any, sem: Any) -> str:
    """mean ± standard error, the mean rounded to the second significant digit of the error."""
    if not finite(mean):
        return "–"
    if not finite(sem) or float(sem) == 0:
        return sig(mean)
    sem = float(sem)
    decimals = min(8, max(0, 1 - int(math.floor(math.log10(abs(sem))))))
    return f"{float(mean):.{decimals}f} ± {sem:.{decimals}f}"


def percent(value: Any, error: Any) -> str:
    """'+1.2 % ± 0.8 %' for relative values, '0' for the reference itself, '–' where not measured."""
    if not (finite(value) and finite(error)):
        return NOT_MEASURED
    if value == 0.0 and error == 0.0:
        return "0"
    return f"{100.0 * value:+.1f} % ± {100.0 * error:.1f} %".replace("-", MINUS)


def thousands(x: Any) -> str:
    """An integer with thousands separators; '–' for what is not one."""
    try:
        return f"{int(x):,}"
    except (TypeError, ValueError):
        return "–"


def untagged(text: str) -> str:
    """HTML without its tags (an image's alt text from its heading)."""
    return re.sub("<[^>]+>", "", text)


def number(value: Any) -> str:
    """A value as a configuration writes it: floats in %g."""
    return f"{value:g}" if isinstance(value, float) else str(value)


def same_label(a: Any, b: Any) -> bool:
    """Value labels match as printed, or as numbers ('0.10' is '0.1')."""
    if str(a).strip() == str(b).strip():
        return True
    return is_number(a) and is_number(b) and float(a) == float(b)


def first_existing(candidates: Sequence[str | Path], probe: str, what: str) -> Path:
    """The first folder holding `probe` (Snakemake's source cache gives a folder named by workflow.source_path
    without its files, so callers put the one beside these scripts last)."""
    for folder in map(Path, candidates):
        if (folder / probe).is_file():
            return folder
    raise FileNotFoundError(f"no {what} ({probe}) in {', '.join(map(str, candidates))}")


def read_csv(path: str | Path) -> list[dict[str, str]]:
    with Path(path).open(encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def templates(folders: Sequence[str | Path], probe: str) -> Any:
    """The templates of the first folder holding `probe` (reports/templates/ last): no autoescaping, since the
    data hold HTML (sub- and superscripts) and `esc` marks what is text; an undefined name is an error."""
    import jinja2

    folder = first_existing([*folders, REPO / "reports" / "templates"], probe, "templates")
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(folder),
        autoescape=False,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters.update(
        esc=esc,
        sig=sig,
        sci=sci,
        signed=signed,
        km=fmt_km,
        signed_km=fmt_signed_km,
        pm=pm,
        percent=percent,
        thousands=thousands,
        untagged=untagged,
        number=number,
    )
    env.tests["finite"] = finite
    env.globals.update(paper_short=PAPER_SHORT, not_measured=NOT_MEASURED, minus=MINUS)
    return env
