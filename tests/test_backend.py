"""Kernel backends (graphrt.runtime.backend): choosing one, the errors when it cannot be
had, and — the point — that the numba backend computes the same frames as the numpy
reference on every example graph, the runtime test graphs and the benchmark's crowd
(fades, jumps, sync, additive, combine, mover), in float64 and float32.

numba is a test dependency: these tests fail, not skip, without it.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import graphrt
import graphrt.fast
from graphrt.bench.reference import write_reference_graph
from graphrt.bench.workload import CrowdHost, Workload
from graphrt.runtime import backend

from conftest import random_inputs

ROOT = Path(__file__).parent.parent
DATA = Path(__file__).parent / "data" / "runtime"

# How far the compiled kernels may be from the reference over a whole run. Measured:
# float rigs (the example graphs) agree exactly; the crowd's quaternions by 6.7e-16
# (float64) and 3e-7 (float32) after 240 frames — polynomial sines round differently.
TOL = {np.dtype(np.float64): 1e-12, np.dtype(np.float32): 4e-6}


def test_names_resolve(monkeypatch):
    monkeypatch.delenv("GRAPHRT_BACKEND", raising=False)
    assert backend.resolve(None) == "numpy"
    assert backend.resolve("NumPy") == "numpy"
    assert backend.resolve("numba") == "numba"
    assert backend.resolve("auto") == "numba"          # numba is installed with the test extras
    assert backend.kernels_for("numpy") is None
    kern = backend.kernels_for("numba")
    assert kern.name == "numba" and backend.kernels_for("auto") is kern


def test_unknown_name_lists_the_choices():
    with pytest.raises(ValueError, match="unknown backend 'cuda'; expected one of numpy, numba, auto"):
        backend.resolve("cuda")


def test_environment_sets_the_default(monkeypatch):
    monkeypatch.setenv("GRAPHRT_BACKEND", "numba")
    g = graphrt.load(ROOT / "graphs" / "character.yaml")
    assert g.backend is None and g.instantiate(2).backend == "numba"
    assert g.instantiate(2, backend="numpy").backend == "numpy"
    monkeypatch.setenv("GRAPHRT_BACKEND", "simd")
    with pytest.raises(ValueError, match="unknown backend 'simd'"):
        g.instantiate(1)


def test_missing_numba_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setattr(graphrt.fast, "_import_problem", lambda: "numba is not installed")
    with pytest.raises(graphrt.fast.BackendUnavailable, match=r"pip install 'graphrt\[fast\]'"):
        graphrt.load(ROOT / "graphs" / "character.yaml", backend="numba")
    assert backend.resolve("auto") == "numpy"
    assert graphrt.load(ROOT / "graphs" / "character.yaml", backend="auto").instantiate(1).backend == "numpy"


_NO_NUMBA = ("import importlib.util, sys; real = importlib.util.find_spec\n"
             "importlib.util.find_spec = lambda n, *a: None if n == 'numba' else real(n, *a)\n")
_BROKEN_NUMBA = "broken"     # a numba package that raises on import (as one built for another numpy)


@pytest.mark.parametrize("prelude, why", [(_NO_NUMBA, "numba is not installed"),
                                          (_BROKEN_NUMBA, "numba is installed but does not import")])
@pytest.mark.parametrize("how", ["option", "environment"])
@pytest.mark.parametrize("command", ["run", "bench"])
def test_cli_without_a_working_numba_is_one_line(tmp_path, prelude, why, how, command):
    import os
    env = dict(os.environ)
    if prelude == _BROKEN_NUMBA:
        fake = tmp_path / "site" / "numba"
        fake.mkdir(parents=True)
        (fake / "__init__.py").write_text("raise ImportError('Numba needs NumPy 2.3 or less')\n")
        env["PYTHONPATH"] = str(tmp_path / "site")
        prelude = "import sys\n"
    code = prelude + "from graphrt.cli.main import main; sys.exit(main(sys.argv[1:]))"
    argv = {"run": ["run", str(ROOT / "graphs" / "character.yaml"), "--duration", "0.1",
                    "--out", str(tmp_path / "o.npz")],
            "bench": ["bench", "--count", "2", "--frames", "1", "--repeats", "1", "--quiet"]}[command]
    if how == "option":
        argv += ["--backend", "numba"]
    else:
        env["GRAPHRT_BACKEND"] = "numba"
    proc = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, cwd=ROOT, env=env)
    assert proc.returncode == 1, proc.stderr
    assert f"graphrt {command}: the 'numba' backend needs numba: pip install 'graphrt[fast]' ({why}" in proc.stderr
    assert "Traceback" not in proc.stderr
    if command == "run" and how == "option":
        auto = subprocess.run([sys.executable, "-c", code, *argv[:-1], "auto"], capture_output=True, text=True,
                              cwd=ROOT, env=env)
        assert auto.returncode == 0 and "numpy backend" in auto.stderr + auto.stdout, auto.stderr


@pytest.mark.parametrize("command", ["run", "bench"])
def test_cli_bad_backend_in_the_environment_is_a_usage_error(command):
    import os
    argv = {"run": ["run", str(ROOT / "graphs" / "character.yaml"), "--duration", "0.1"],
            "bench": ["bench", "--count", "2", "--frames", "1", "--repeats", "1", "--quiet"]}[command]
    proc = subprocess.run([sys.executable, "-m", "graphrt.cli.main", *argv], capture_output=True, text=True,
                          cwd=ROOT, env=dict(os.environ, GRAPHRT_BACKEND="simd"))
    assert proc.returncode == 2, proc.stderr
    assert "unknown backend 'simd'; expected one of numpy, numba, auto (from $GRAPHRT_BACKEND)" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_cli_run_without_numba_says_how_to_install(tmp_path):
    # A child process where numba cannot be found: the CLI prints one line, exit 1.
    code = ("import importlib.util, sys; real = importlib.util.find_spec\n"
            "importlib.util.find_spec = lambda n, *a: None if n == 'numba' else real(n, *a)\n"
            "from graphrt.cli.main import main; sys.exit(main(sys.argv[1:]))")
    proc = subprocess.run([sys.executable, "-c", code, "run", str(ROOT / "graphs" / "character.yaml"),
                           "--backend", "numba", "--duration", "0.1", "--out", str(tmp_path / "o.npz")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 1, proc.stderr
    assert "graphrt run: the 'numba' backend needs numba: pip install 'graphrt[fast]'" in proc.stderr
    assert "Traceback" not in proc.stderr


def _drive(graph, name: str, count: int, frames: int, seed: int):
    """Frames of an instance set of `graph` on backend `name`, with random parameters
    and events (the same for every backend)."""
    crowd = graph.instantiate(count, seed=seed, backend=name)
    rng = np.random.default_rng(seed)
    out = []
    for k in range(frames):
        random_inputs(crowd, rng, k, every=11, p_event=0.08)
        f = crowd.update(1 / 60 if k % 7 else 1 / 40)
        out.append((f.pose.floats, f.pose.quats, f.mover, crowd._st.cur.copy()))
    return out


def _compare(ref, fast, dtype):
    tol = TOL[np.dtype(dtype)]
    for k, ((f0, q0, m0, s0), (f1, q1, m1, s1)) in enumerate(zip(ref, fast)):
        np.testing.assert_array_equal(s0, s1, err_msg=f"frame {k}: machine states differ")
        np.testing.assert_allclose(f1, f0, rtol=tol, atol=tol, err_msg=f"frame {k}: floats")
        np.testing.assert_allclose(q1, q0, rtol=0, atol=tol, err_msg=f"frame {k}: quaternions")
        np.testing.assert_allclose(m1, m0, rtol=tol, atol=tol, err_msg=f"frame {k}: movers")


def _graph_files():
    files = sorted((ROOT / "graphs").glob("*.yaml"))
    files += [DATA / f"{n}.yaml" for n in ("all_nodes", "fades", "nested", "named_sync", "blend")]
    return [p for p in files if p.exists()]


@pytest.mark.parametrize("path", _graph_files(), ids=lambda p: p.stem)
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_numba_frames_match_numpy(path, dtype):
    g = graphrt.load(path, dtype=np.dtype(dtype))
    ref = _drive(g, "numpy", count=7, frames=90, seed=5)
    fast = _drive(g, "numba", count=7, frames=90, seed=5)
    _compare(ref, fast, g.dtype)


@pytest.fixture(scope="module")
def crowd_graph(tmp_path_factory):
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_numba_matches_numpy_on_the_benchmark_crowd(crowd_graph, dtype):
    """The reference crowd: instances in idle, locomotion and jump, fading, with aim and lean."""
    results = {}
    for name in ("numpy", "numba"):
        g = graphrt.load(crowd_graph, dtype=np.dtype(dtype), backend=name)
        crowd = g.instantiate(96)
        host = CrowdHost(crowd, Workload.build(96, 240, seed=2))
        frames = []
        for k in range(240):
            host.apply(k)
            f = crowd.update(1 / 60)
            frames.append((f.pose.floats, f.pose.quats, f.mover, crowd._st.cur.copy()))
        results[name] = frames
    _compare(results["numpy"], results["numba"], np.dtype(dtype))
    states = np.concatenate([s for *_, s in results["numba"]], axis=1)
    assert len(np.unique(states)) == 3, "the workload should visit idle, locomotion and jump"


def test_bench_rows_name_their_backend(capsys):
    from graphrt.cli.main import main
    assert main(["bench", "--count", "3", "--frames", "2", "--repeats", "1", "--warmup", "1", "--no-shares",
                 "--no-naive", "--load-repeats", "0", "--quiet", "--json",
                 "--backend", "numpy", "--backend", "numba"]) == 0
    result = json.loads(capsys.readouterr().out)
    rows = {r["backend"]: r for r in result["rows"]}
    assert set(rows) == {"numpy", "numba"}
    assert rows["numpy"]["numpy_ratio"] is None and rows["numba"]["numpy_ratio"] > 0
    assert result["machine"]["numba"]


@pytest.mark.parametrize("name", ["numpy", "numba"])
def test_frames_keep_their_values_after_later_updates(crowd_graph, name):
    """A Frame's arrays belong to the caller: later updates (which reuse the runtime's
    frame buffers, and may assemble a combine in its base's arrays) never change them."""
    from graphrt.bench.reference import reference_document
    # Quaternion rigs whose output is a player, or a machine whose instances all sit in
    # one clip state: outputs that live in reused buffers until copied.
    variants = []
    for name_out in ("body", "aim_11_p"):
        path = crowd_graph.parent / f"out_{name_out}.yaml"
        path.write_text(reference_document().replace("output: aimed", f"output: {name_out}"))
        variants.append(path)
    for path in [crowd_graph, *variants, *_graph_files()]:
        g = graphrt.load(path, backend=name)
        crowd = g.instantiate(40, seed=1)
        P = g.parameters
        for i, pname in enumerate(P.names):
            if P.types[i] == "float":
                lo, hi = max(P.minimum[i], -2.0), min(P.maximum[i], 3.0)
                crowd.set(pname, np.linspace(lo, hi, 40))
        kept = []
        for k in range(30):
            f = crowd.update(1 / 60)
            kept.append((f, f.pose.floats.copy(), f.pose.quats.copy(), f.mover.copy()))
        for f, floats, quats, mover in kept:
            np.testing.assert_array_equal(f.pose.floats, floats, err_msg=str(path))
            np.testing.assert_array_equal(f.pose.quats, quats, err_msg=str(path))
            np.testing.assert_array_equal(f.mover, mover, err_msg=str(path))


def test_kernel_cache_is_dropped_when_a_fast_source_changes(tmp_path):
    """numba keys a cached kernel on its own file; the package digest catches helpers."""
    from graphrt.fast import _STAMP, refresh_kernel_cache
    (tmp_path / "blend.lerp-1.py311.nbi").write_bytes(b"index")
    (tmp_path / "blend.lerp-1.py311.1.nbc").write_bytes(b"code")
    (tmp_path / "other.pyc").write_bytes(b"kept")
    assert refresh_kernel_cache(tmp_path) is True            # no stamp yet: stale
    assert sorted(p.name for p in tmp_path.iterdir()) == [_STAMP, "other.pyc"]
    (tmp_path / "blend.lerp-1.py311.nbi").write_bytes(b"index")
    assert refresh_kernel_cache(tmp_path) is False           # same sources: kept
    assert (tmp_path / "blend.lerp-1.py311.nbi").exists()
    (tmp_path / _STAMP).write_text("0" * 64 + "\n")           # as after an upgrade or an edit
    assert refresh_kernel_cache(tmp_path) is True
    assert not (tmp_path / "blend.lerp-1.py311.nbi").exists()


def test_every_compiled_kernel_runs(monkeypatch, crowd_graph):
    """The comparisons above would pass if the numba backend silently fell back to numpy
    everywhere: count the kernels' calls and the cases they took (returned True)."""
    real = backend.kernels_for("numba")
    taken = {f: 0 for f in backend.Kernels.__dataclass_fields__ if f != "name"}

    def spy(field, fn):
        def call(*args, **kwargs):
            result = fn(*args, **kwargs)
            if result is not None and result is not False:
                taken[field] += 1
            return result
        return call

    fields = {f: spy(f, getattr(real, f)) for f in taken}
    runs = [(crowd_graph, {}), (ROOT / "graphs" / "upper_lower.yaml", {"aim_weight": np.linspace(0.1, 0.9, 8)}),
            (ROOT / "graphs" / "character.yaml", {})]
    # Whole clips of the common shape take `bind_clip`; a second pass without it runs the
    # group kernels that every other clip shape takes.
    for whole_clips in (True, False):
        kernels = dict(fields) if whole_clips else dict(fields, bind_clip=None)
        monkeypatch.setitem(backend._LOADED, "numba", backend.Kernels("numba", **kernels))
        for path, params in runs:
            crowd = graphrt.load(path, backend="numba").instantiate(8)
            for name, value in params.items():
                crowd.set(name, value)
            for _ in range(5):
                crowd.update(1 / 60)
    assert all(taken.values()), f"kernels never taken: {[f for f, n in taken.items() if not n]}"


def test_cache_folders_are_where_numba_puts_the_kernels(monkeypatch, tmp_path):
    from numba.core.caching import UserProvidedCacheLocator
    import graphrt.fast.sampling as fs
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    sub = UserProvidedCacheLocator.get_suitable_cache_subpath(fs.__file__)
    folders = graphrt.fast.kernel_cache_folders()
    assert folders[0] == Path(fs.__file__).parent / "__pycache__"
    assert tmp_path / sub in folders


@pytest.mark.parametrize("name", ["numpy", "numba"])
def test_warm_up_runs_a_throwaway_set(name):
    """`warm_up` drives its own set (every parameter over its range, every event once)
    and leaves nothing behind: a real set afterwards starts from the initial state."""
    for path in (ROOT / "graphs" / "character.yaml", ROOT / "graphs" / "upper_lower.yaml"):
        g = graphrt.load(path, backend=name)
        assert g.warm_up(updates=12) > 0.0
        fresh = g.instantiate(3)
        ref = graphrt.load(path, backend=name).instantiate(3)
        a, b = fresh.update(1 / 60), ref.update(1 / 60)
        np.testing.assert_array_equal(a.pose.floats, b.pose.floats)
        np.testing.assert_array_equal(a.mover, b.mover)
