"""Each study's numbers beside the dissertation's (``reproduction.csv``; issue 16)."""

from teleoplab.studies.reproduction.table import (
    COLUMNS,
    agreement,
    html_section,
    load_values,
    markdown_section,
    reproduction_table,
    write_reproduction,
)

__all__ = [
    "COLUMNS",
    "agreement",
    "html_section",
    "load_values",
    "markdown_section",
    "reproduction_table",
    "write_reproduction",
]
