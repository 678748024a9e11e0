"""Builder tests run headless: the variable must be set before anything imports Exudyn."""

import os

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
