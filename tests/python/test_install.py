"""How the package gets installed and what its import says when it cannot load (docs/python.md
"Install"): `cmake --install BUILD --component python` gives a package that imports from its
install folder and finds its own scenarios; the version is CMakeLists.txt's (and the pip
distribution's, when that is what is imported); an extension built for another CPython and a
missing one are each refused in one line that says what is wrong and how to rebuild. The pip
route and NumPy 2: test_pip_install.py, test_numpy2.py."""

import importlib.metadata
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig

import pytest

import areq

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKAGE_DIR = os.path.dirname(os.path.abspath(areq.__file__))
EXT_SUFFIX = sysconfig.get_config_var("EXT_SUFFIX")


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AREQ_CONFIG_DIR")}
    env.update(extra)
    return env


def import_areq(python, pythonpath, cwd, code="import areq"):
    """(return code, the last line of stderr) of `python -c code` with only `pythonpath`."""
    proc = subprocess.run([python, "-c", code], capture_output=True, text=True, cwd=cwd,
                          env=clean_env(PYTHONPATH=str(pythonpath)))
    lines = proc.stderr.strip().splitlines()
    return proc.returncode, (lines[-1] if lines else ""), proc.stdout


def pip_distribution():
    """The installed areq-marl distribution when it is the `areq` imported here, else None."""
    try:
        dist = importlib.metadata.distribution("areq-marl")
    except importlib.metadata.PackageNotFoundError:
        return None
    files = [str(dist.locate_file(f)) for f in dist.files or [] if f.name == "__init__.py"]
    return dist if os.path.abspath(areq.__file__) in map(os.path.abspath, files) else None


def test_version_is_the_cmake_projects():
    with open(os.path.join(SOURCE_DIR, "CMakeLists.txt")) as f:
        version = re.search(r"project\(areq VERSION ([0-9.]+)", f.read()).group(1)
    assert areq.__version__ == version
    assert areq._core.__version__ == version
    dist = pip_distribution()
    if dist is not None:
        assert dist.version == version


def test_cmake_installed_package_imports_and_finds_its_scenarios(build_dir, tmp_path):
    built = os.path.join(build_dir, "python", "areq", "_core" + EXT_SUFFIX)
    if not os.path.isfile(built):
        pytest.skip(f"areq-skip: {build_dir} has no extension for this interpreter ({built})")
    stage = tmp_path / "stage"
    env = dict(os.environ, DESTDIR=str(stage))
    subprocess.run(["cmake", "--install", build_dir, "--component", "python"], check=True,
                   capture_output=True, env=env)
    inits = list(stage.rglob("areq/__init__.py"))
    assert len(inits) == 1, inits
    package = inits[0].parent
    assert list(package.glob("_core*.so")) and (package / "bench.py").is_file()
    assert (package / "_spaces.py").is_file() and (package / "gap_v0.py").is_file()
    assert (package / "configs" / "scenarios" / "default.yaml").is_file()

    code = (
        "import json, areq, areq.gap_v0\n"
        "env = areq.gap_v0.parallel_env('huge')\n"
        "obs, _ = env.reset()\n"
        "print(json.dumps({'file': areq.__file__, 'scenario': areq.find_scenario('huge'),"
        " 'agents': len(obs)}))\n"
    )
    rc, err, out = import_areq(sys.executable, package.parent, tmp_path, code)
    if rc != 0 and "reads NumPy 1's arrays only" in err:  # its refusal: test_numpy2.py
        pytest.skip(f"areq-skip: {build_dir}'s extension does not load under this NumPy: {err}")
    assert rc == 0, err
    got = json.loads(out)
    assert got["file"] == str(package / "__init__.py")
    assert got["scenario"] == str(package / "configs" / "scenarios" / "huge.yaml")
    assert got["agents"] == 64


def copy_of_package(tmp_path):
    target = tmp_path / "site" / "areq"
    shutil.copytree(PACKAGE_DIR, target, ignore=shutil.ignore_patterns("__pycache__"))
    return target


def test_an_extension_for_another_cpython_is_named(tmp_path):
    package = copy_of_package(tmp_path)
    (package / ("_core" + EXT_SUFFIX)).rename(package / "_core.cpython-399-x86_64-linux-gnu.so")
    rc, err, _ = import_areq(sys.executable, package.parent, tmp_path)
    assert rc != 0
    running = sys.version.split()[0]
    assert err.startswith(
        f"ImportError: areq._core in {package} is built for CPython 3.99 "
        f"(_core.cpython-399-x86_64-linux-gnu.so), and this is CPython {running} "
        f"({sys.executable}): build it for this one with `pip install .`"
    ), err


def test_a_missing_extension_is_named(tmp_path):
    package = copy_of_package(tmp_path)
    (package / ("_core" + EXT_SUFFIX)).unlink()
    rc, err, _ = import_areq(sys.executable, package.parent, tmp_path)
    assert rc != 0
    assert err.startswith(f"ImportError: areq._core is missing from {package}, running CPython"), err
