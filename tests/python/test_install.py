"""`cmake --install BUILD --component python` (docs/python.md "Install"): the installed package
imports from its install folder, outside the build and source trees, and finds the named
scenarios in its own copy of configs/scenarios."""

import json
import os
import subprocess
import sys


def test_installed_package_imports_and_finds_its_scenarios(build_dir, tmp_path):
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
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AREQ_CONFIG_DIR")}
    clean["PYTHONPATH"] = str(package.parent)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, cwd=tmp_path, env=clean).stdout
    got = json.loads(out)
    assert got["file"] == str(package / "__init__.py")
    assert got["scenario"] == str(package / "configs" / "scenarios" / "huge.yaml")
    assert got["agents"] == 64
