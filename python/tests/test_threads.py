"""Plans are reusable across Python threads, and computations release the GIL."""

import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import wlmap


@pytest.mark.parametrize("name", ["ks", "mrlens", "glimpse"])
def test_one_plan_used_by_several_threads_gives_the_sequential_results(name):
    sims = [wlmap.simulate(field=53, realisation=r) for r in range(6)]
    plan = wlmap.Method(name).plan(sims[0].survey)

    def run(sim):
        return plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma).map

    sequential = [run(s) for s in sims]
    with ThreadPoolExecutor(max_workers=3) as pool:
        # Each realisation twice, interleaved, so that the same plan serves concurrent calls.
        concurrent = list(pool.map(run, sims + sims))
    for i, m in enumerate(concurrent):
        assert np.array_equal(m, sequential[i % len(sims)]), f"call {i}"


def test_reconstruct_releases_the_gil():
    # With a switch interval of 100 s the interpreter never takes the GIL from a thread that
    # holds it, so the main thread can run while the worker is busy only if the worker's
    # reconstruct released it.
    sim = wlmap.simulate(field=53, realisation=0)
    plan = wlmap.Method("glimpse").plan(sim.survey)
    done = threading.Event()
    seen_running = []

    def work():
        for _ in range(20):
            plan.reconstruct(sim.gamma1, sim.gamma2, noise=sim.noise_sigma)
        done.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        t = threading.Thread(target=work)
        t.start()
        # Sleeping releases the GIL: the worker starts and enters reconstruct.
        done.wait(0.01)
        seen_running.append(not done.is_set())
        t.join()
    finally:
        sys.setswitchinterval(old)
    assert seen_running == [True], "the main thread could not run while reconstruct was busy"
