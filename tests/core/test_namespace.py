"""The bundled packages install under ``tracer_bt``: a user's own ``skills/`` or ``trees/``
folder (the natural names for their own work) never shadows them."""

import subprocess
import sys


def _user_project(root):
    """A project folder with its own skills, trees, robots and perception packages."""
    for name in ("skills", "trees", "robots", "perception"):
        (root / name).mkdir()
        (root / name / "__init__.py").write_text(f'"""The user\'s own {name}."""\nMINE = True\n')
    (root / "trees" / "my_task.yaml").write_text("not a tracer-bt tree: the user's own data\n")
    return root


def test_validate_from_a_folder_with_its_own_skills_and_trees(tmp_path):
    project = _user_project(tmp_path)
    done = subprocess.run(
        [sys.executable, "-m", "tracer_bt", "validate", "fold_hoodie"],
        cwd=project,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_library_finds_its_trees_and_skills_beside_user_packages(tmp_path):
    project = _user_project(tmp_path)
    code = (
        "import skills, trees, tracer_bt\n"
        "from tracer_bt.loader.resolve import list_trees\n"
        "from tracer_bt.skill import registered_skills\n"
        "import tracer_bt.skills\n"
        "tree = tracer_bt.load_tree('fold_hoodie')\n"
        "print(skills.MINE, trees.MINE, 'fold_hoodie' in list_trees(),"
        " 'pick_place' in registered_skills(), tree is not None)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=project, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True"] * 5


def test_installed_names_are_namespaced():
    import tracer_bt.perception
    import tracer_bt.robots
    import tracer_bt.skills
    import tracer_bt.trees

    for module in (tracer_bt.skills, tracer_bt.robots, tracer_bt.perception, tracer_bt.trees):
        assert module.__name__.startswith("tracer_bt.")
