#!/usr/bin/env bash
# Checkpoints between the two LibTorch builds (docs/install.md "Checkpoints between the builds"):
# DEBIAN_AREQ (LibTorch 1.13) and INDEX_AREQ (the index's torch 2.x).
#  - a checkpoint of either build evaluates identically in the other;
#  - a 2.x checkpoint resumes in the 1.13 build, and the weights after 300 more env steps agree
#    with the 2.x build's own resume to float rounding (so the Adam moments were restored:
#    the updates moved the weights by orders of magnitude more than that);
#  - the 2.x build refuses, in one line, a torch package of another version than its own (a
#    stand-in package: links to its torch/lib and nvidia/, and a version.py saying 2.99.0);
#  - a 1.13 checkpoint is refused by the 2.x build with one line (LibTorch 2.x misreads 1.x's
#    optimizer keys), exit 2, and the run folder is left as it was (but for train.lock, which
#    every start rewrites with its pid).
# The weights are read by Debian's python3-torch (torch.jit.load of the agent.pt archives).
# Usage: cross_build_test.sh DEBIAN_AREQ INDEX_AREQ
set -euo pipefail
debian="$1"
index="$2"
py=/usr/bin/python3
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
source "$(dirname "$0")/lib.sh"
"$py" -c 'import torch' 2>/dev/null || fail "$py lacks torch (apt-get install python3-torch)"
"$index" --version | grep -q "torch package" || fail "$index is not built against a torch package"
"$debian" --version | grep -q "LibTorch 1\." || fail "$debian is not built against LibTorch 1.x"

# Another torch package than the one the command was built for is refused before any work.
lib=$("$index" --version | sed -n 's/.* loaded from \(.*\)$/\1/p')
package=$(dirname "$(dirname "$lib")")  # SITE/torch
mkdir -p "$out/other/torch/lib"
ln -s "$package"/lib/* "$out/other/torch/lib/"
[ ! -d "$package/../nvidia" ] || ln -s "$package/../nvidia" "$out/other/nvidia"
sed "s/^__version__ = .*/__version__ = '2.99.0'/" "$package/version.py" >"$out/other/torch/version.py"
set +e
msg=$(LD_LIBRARY_PATH="$out/other/torch/lib" "$index" sweep status "$out" 2>&1)
rc=$?
set -e
[ "$rc" = 2 ] || fail "another torch package: exit $rc, expected 2: $msg"
case "$msg" in
  "areq: error: areq was built against torch "*" but loads torch 2.99.0 ($out/other/torch/lib/"*) ;;
  *) fail "another torch package is not refused in one line naming both: $msg" ;;
esac

# Each build's checkpoint evaluates the same in the other.
"$index" train "${tiny_run[@]}" --set t_max=200 --out "$out/from_index" >/dev/null
"$debian" train "${tiny_run[@]}" --set t_max=200 --out "$out/from_debian" >/dev/null
for run in from_index from_debian; do
  a=$("$debian" eval --run "$out/$run" --episodes 8)
  b=$("$index" eval --run "$out/$run" --episodes 8)
  [ "$a" = "$b" ] || fail "$run evaluates differently: 1.13 '$a', 2.x '$b'"
done

# A 2.x checkpoint resumes in 1.13 as in 2.x.
cp -r "$out/from_index" "$out/index_in_debian"
cp -r "$out/from_index" "$out/index_in_index"
"$debian" train --resume "$out/index_in_debian" --set t_max=500 --quiet >/dev/null
"$index" train --resume "$out/index_in_index" --set t_max=500 --quiet >/dev/null
"$py" - "$out" <<'PY' || fail "the 1.13 resume of a 2.x checkpoint does not match the 2.x resume"
import sys, torch
out = sys.argv[1]
def weights(run, t):
    return dict(torch.jit.load(f"{out}/{run}/checkpoints/{t}/agent.pt").state_dict())
a, b = weights("index_in_debian", 500), weights("index_in_index", 500)
start = weights("from_index", 200)
differ = max((a[k] - b[k]).abs().max().item() for k in a)
moved = max((b[k] - start[k]).abs().max().item() for k in b)
print(f"cross_build: weights at 500 differ by {differ:.3g} between the builds; the updates moved them by {moved:.3g}")
sys.exit(0 if differ <= 1e-6 and moved >= 1e-4 else 1)
PY

# A 1.13 checkpoint is refused by 2.x in one line, and nothing in the run folder changes.
files() { (cd "$1" && find . -type f ! -name train.lock -exec md5sum {} + | sort); }
before=$(files "$out/from_debian")
set +e
msg=$("$index" train --resume "$out/from_debian" --set t_max=500 --quiet 2>&1 >/dev/null)
rc=$?
set -e
[ "$rc" = 2 ] || fail "resuming a 1.13 checkpoint in 2.x exited $rc, expected 2: $msg"
[ "$(printf '%s\n' "$msg" | wc -l)" = 1 ] || fail "the refusal is not one line: $msg"
case "$msg" in
  *"optimizer.pt' holds an optimizer state written by LibTorch 1.x"*"LibTorch 1.x (the Debian route)"*) ;;
  *) fail "the refusal does not say why and what to do: $msg" ;;
esac
after=$(files "$out/from_debian")
[ "$before" = "$after" ] || fail "the refused resume changed the run folder"
echo "cross_build: ok"
