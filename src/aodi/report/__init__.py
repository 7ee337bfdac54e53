"""Reports: documents built from computed results (never recomputing them).

* :mod:`.document` - a small document model (headings, paragraphs, tables,
  figures) and its two renderings, Markdown and one self-contained HTML page;
* :mod:`.loop` - the report of one loop (``aodi analyze CONFIG --out DIR``).
"""

from .document import Document as Document
from .loop import write_loop_report as write_loop_report

__all__ = ["Document", "write_loop_report"]
