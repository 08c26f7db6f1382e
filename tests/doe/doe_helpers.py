"""Shared by the DOE tests (imported by them as ``.doe_helpers``): tiny study files (a ground
scenario, short horizon) and one real two-worker Dask LocalCluster for the Dask tests' module
(a start costs seconds)."""
import textwrap

import pytest

TINY = """\
description: tiny test study
scenario: pedal_kick
set: ["rods.summing=!RodEndClearance {{}}", "simulation.duration_s={duration}"]
reference:
  set: ["rods.summing=!RigidConnection {{}}"]
design: {{type: full_factorial}}
factors:
  - name: summing_clearance
    paths: [rods.summing.clearance_m]
    levels: [2.0e-5, 2.6e-4]
    unit: m
  - name: {second}
    paths: [{second_path}]
    levels: {second_levels}
responses:
  - {{max_abs_difference: {{signal: rudder_deg, after_s: {after}}}}}
  - {{peak_abs: {{signal: rudder_deg}}}}
objective: max_abs_difference_rudder_deg
"""

# a fixed-step explicit Euler past its stability limit: the state goes non-finite (a failed run)
UNSTABLE = "{integration_scheme: explicit_euler, max_step_size: 0.005, use_error_control: false}"
STABLE = ("{integration_scheme: radau3, accuracy: 1.0e-3, max_step_size: 0.1, "
          "use_error_control: true}")


def write_tiny(path, duration=0.3, failing=False, levels3=False, extra=""):
    """A 2^2 (or 2^3 with ``levels3``) study on pedal_kick; with ``failing`` the second factor
    is the integrator, one level of which fails."""
    if failing:
        second, second_path, second_levels = "integrator", "simulation.integrator", \
            f"[{STABLE}, {UNSTABLE}]"
    else:
        second, second_path, second_levels = ("feel_damping", "feel.damping_N_s_per_m",
                                              "[150.0, 300.0]")
    text = TINY.format(duration=duration, after=min(0.2, duration / 2), second=second,
                       second_path=second_path, second_levels=second_levels)
    if failing:       # the integrator levels act on Drake's Simulator, not the CVODE default
        text = text.replace('"simulation.duration_s=',
                            '"simulation.backend=drake", "simulation.duration_s=')
    if levels3:
        text = text.replace("responses:", "  - {name: pretension, paths: [cables.pretension_N], "
                            "levels: [420.0, 470.0]}\nresponses:")
    path.write_text(text + textwrap.dedent(extra))
    return path


@pytest.fixture
def tiny():
    """``write_tiny`` for a test: tiny(path, duration=..., failing=..., levels3=...)."""
    return write_tiny


@pytest.fixture(scope="module")
def dask_client():
    """Closed after its module: an in-process cluster's event-loop threads must not outlive
    the Dask tests (the garbage collector running there could free pydrake objects that the
    other tests made, which aborted the suite once)."""
    import logging
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()
