"""Every name a package face exports in ``__all__`` exists (no stale exports).

Walks tracer_bt (every module) and the package faces of tracer_bt.skills, tracer_bt.robots and
tracer_bt.perception (installed from the top-level folders) that exist in this checkout.
"""

import importlib
import importlib.util
import pkgutil

import pytest

ROOTS = ("tracer_bt", "tracer_bt.skills", "tracer_bt.robots", "tracer_bt.perception")


def _faces():
    found = []
    for root in ROOTS:
        try:
            package = importlib.import_module(root)
        except ImportError:
            continue
        found.append(root)
        for info in pkgutil.walk_packages(package.__path__, prefix=f"{root}."):
            if info.ispkg or root == "tracer_bt":
                if info.name == "tracer_bt.__main__":
                    continue  # running it is the CLI
                found.append(info.name)
    return found


@pytest.mark.parametrize("name", _faces())
def test_every_exported_name_exists(name):
    module = importlib.import_module(name)
    exported = getattr(module, "__all__", None)
    if exported is None:
        is_package = importlib.util.find_spec(name).submodule_search_locations is not None
        if name.startswith("tracer_bt") and not name.startswith(ROOTS[1:]) and is_package:
            pytest.fail(f"package {name} has no __all__")
        pytest.skip(f"{name} declares no __all__ (nothing exported to check)")
    assert len(set(exported)) == len(exported), f"{name}.__all__ lists a name twice"
    missing = [n for n in exported if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names missing attributes: {missing}"


def test_top_level_face_is_lazy_and_complete():
    """``import tracer_bt`` stays light; the names users need resolve on first use."""
    from .snippets import run_python

    code = (
        "import sys, tracer_bt\n"
        "eager = sorted(m for m in ('tracer_bt.loader', 'tracer_bt.runner', 'tracer_bt.launch',"
        " 'tracer_bt.render', 'yaml') if m in sys.modules)\n"
        "import tracer_bt.loader, tracer_bt.runner, tracer_bt.launch, tracer_bt.providers\n"
        "same = [tracer_bt.load_tree is tracer_bt.loader.load_tree,"
        " tracer_bt.RunOptions is tracer_bt.providers.RunOptions,"
        " tracer_bt.run_task is tracer_bt.launch.run_task,"
        " tracer_bt.Runner is tracer_bt.runner.Runner]\n"
        "print(eager, same)\n"
    )
    assert run_python(code) == "[] [True, True, True, True]"
    import tracer_bt

    assert set(tracer_bt._LAZY) <= set(tracer_bt.__all__)
    assert set(tracer_bt._LAZY) <= set(dir(tracer_bt))
    with pytest.raises(AttributeError, match=r"did you mean 'load_tree'\?"):
        tracer_bt.load_tre  # noqa: B018
