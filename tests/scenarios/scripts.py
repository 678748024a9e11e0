"""Load a scenario script (scenarios/<name>.py, not a package) as a module for the tests."""

import importlib.util

from kneeexu.paths import PROJECT_ROOT


def load_script(name: str):
    spec = importlib.util.spec_from_file_location(f"{name}_script",
                                                  PROJECT_ROOT / "scenarios" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
