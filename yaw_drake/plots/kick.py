"""Plot of one ch. 5 kick run (``yaw_drake.model.kick``): the rudder with and without the
nonlinearities, their difference (the objective), the primary feel unit's energy and the
rudder's kinetic energy (the thesis' Figs. 5.13-5.15), from the data handed in."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import plt, save


def plot_kick(t, rudder_with, rudder_without, difference, feel_energy, rudder_ke, responses,
              path, title="ch. 5 kick", secondary_feel_energy=None):
    """t (s) and the signals on it (deg, deg, deg, J, J); ``responses`` marks the window and the
    onset; the energies are drawn over the window (after the pedal motion). Returns the path."""
    fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    ax[0].plot(t, rudder_with, label="with clearance and stiction")
    ax[0].plot(t, rudder_without, "--", label="without (twin)")
    ax[0].set_ylabel("rudder (deg)")
    ax[0].legend(loc="best")
    ax[0].set_title(f"{title}: objective {responses['kick_objective_deg']:.4f} deg, onset "
                    f"{responses['kick_onset_s']:.2f} s, rise {responses['kick_rise_s']:.2f} s "
                    f"(thesis ~0.14 deg, ~10 s, ~2 s)")
    ax[1].plot(t, difference, color="C3")
    ax[1].set_ylabel("with - without (deg)")
    for key, style in (("after_s", ":"), ("kick_onset_s", "--")):
        v = responses.get(key)
        if v is not None and np.isfinite(v):
            for a in ax:
                a.axvline(v, color="grey", ls=style, lw=0.8)
    win = np.asarray(t) >= responses.get("after_s", 0.0)
    tw = np.asarray(t)[win]
    ax[2].plot(tw, np.asarray(feel_energy)[win] * 1e6, label="primary feel unit, stored")
    if secondary_feel_energy is not None:
        ax[2].plot(tw, np.asarray(secondary_feel_energy)[win] * 1e6,
                   label="secondary feel unit, stored")
    ax[2].plot(tw, np.asarray(rudder_ke)[win] * 1e6, label="rudder kinetic")
    ax[2].set_ylabel("energy after the pedal motion (uJ)")
    ax[2].set_xlabel("time (s)")
    ax[2].legend(loc="best")
    return save(fig, Path(path))
