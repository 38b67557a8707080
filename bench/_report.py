"""The end of every measure-and-value benchmark: a table on the terminal and a JSON file."""

from __future__ import annotations

import json
from pathlib import Path

from rich.console import Console
from rich.table import Table


def report(rows: dict, title: str, out: Path, number: str = "{:.4g}") -> None:
    table = Table(title=title)
    table.add_column("measure")
    table.add_column("value")
    for k, v in rows.items():
        table.add_row(k, number.format(v) if isinstance(v, float) else str(v))
    Console().print(table)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=1) + "\n")
