"""`pullup-jsb view`: one self-contained, offline HTML page per run folder.

The folder's kind is recognised by its files (`detect`); each kind has its page module (`drop`,
`tune`, `monte_carlo`, `replay`, `sensitivity`, `study`), built from the shared parts in
`page` (the HTML shell with plotly's JavaScript embedded, tables, the selection panel) and
`panels` (the paper's Fig. 16 drop panels). Plotly is imported only when a page is written.

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`logs`, `runs`, `nsga2`, `tuning`, `calibration`, `studies`.
"""

from harness.view.detect import ViewError, detect_kind
from harness.view.write import ViewResult, write_view

__all__ = ["ViewError", "ViewResult", "detect_kind", "write_view"]
