"""The NumPy check of areq._core (areq_module.cc) under NumPy 2, run by the interpreter named by
AREQ_NUMPY2_PYTHON (the same CPython version as this build's, with NumPy >= 2; scripts/test.sh
makes one): an extension built with pybind11 < 2.12 refuses to load in one line, one built with a
later pybind11 loads and its pool's views hold the right values."""

import os
import subprocess
import sys

import pytest

import areq
from test_install import PACKAGE_DIR, clean_env, import_areq


def test_numpy2_is_refused_by_an_old_pybind11_build_and_read_right_by_a_new_one(tmp_path):
    """AREQ_NUMPY2_PYTHON: an interpreter of this same CPython version with NumPy >= 2
    (scripts/test.sh makes one). An extension built with pybind11 < 2.12 (Debian 12's 2.10)
    refuses to load under it; one built with a later pybind11 loads and its pool's views hold
    the right values."""
    python = os.environ.get("AREQ_NUMPY2_PYTHON")
    if not python:
        pytest.skip("areq-skip: AREQ_NUMPY2_PYTHON (a python with NumPy 2) is not set")
    probe = subprocess.run([python, "-c", "import sys, numpy; print(sys.version_info[:2], "
                                          "numpy.__version__)"],
                           capture_output=True, text=True, check=True, env=clean_env()).stdout
    assert probe.startswith(str(sys.version_info[:2])), probe
    numpy_version = probe.split()[-1]
    assert int(numpy_version.split(".")[0]) >= 2, probe
    pybind11 = tuple(int(x) for x in areq._core.pybind11_version.split("."))
    code = (
        "import areq, numpy as np\n"
        "pool = areq.EnvPool('small', num_envs=2, seed=3)\n"
        "obs, info = pool.reset()\n"
        "single = areq.GapEnv('small')\n"
        "o, _ = single.reset(options={'episode_seed': areq.derive_seed(3, 1, 0)})\n"
        "assert (obs['local_map'][1, 0] == o['agent_0']['local_map']).all()\n"
        "assert (info['state'][1] == single.state()).all()\n"
        "print(obs['local_map'].strides)\n"
    )
    rc, err, out = import_areq(python, os.path.dirname(PACKAGE_DIR), tmp_path, code)
    if pybind11 < (2, 12):
        assert rc != 0
        assert err == (
            f"ImportError: areq._core was built with pybind11 {areq._core.pybind11_version}, "
            f"which reads NumPy 1's arrays only, and this is NumPy {numpy_version}: reinstall "
            "areq with `pip install .` in the source tree (it builds with pybind11 >= 2.12 from "
            "the package index), or use NumPy 1 (pip install 'numpy<2')"
        ), err
    else:
        assert rc == 0, err
        assert out.strip() == str((2 * 2 * 11 * 11 * 4, 2 * 11 * 11 * 4, 11 * 11 * 4, 11 * 4, 4))
