"""Regenerate ``src/antiswing/models/data/supply_raos.csv``: the ``supply`` RAO preset.

The RAOs of a box-shaped hull of the main dimensions of a typical offshore supply vessel,
computed with the linear potential-flow panel code Capytaine (https://capytaine.org; BEM, Nemoh's
Green function, the irregular frequencies (the first near 1.49 rad/s) removed by a lid on the
interior waterplane), zero forward speed, deep water, 0.2-2.6 rad/s (waves down to 9 m; the
panels, 1.7 m x 1.5 m x 1.5 m, resolve 1/8 of that wavelength; above 2.6 rad/s the table
holds its last, small values):

* length 80 m, beam 18 m, draught 6 m (displacement 8856 t in sea water, 1025 kg/m^3);
* centre of gravity at midship on the centre line, 6.0 m above the keel (GM_T 1.47 m by
  Capytaine's hydrostatics; natural roll period 12.2 s with the added mass);
* radii of gyration 0.35 B (roll), 0.25 L (pitch), 0.26 L (yaw);
* a linear viscous roll damping of 8 % of critical at the roll natural frequency (potential flow
  alone under-damps roll; 5-10 % is the usual range for a ship hull with bilge keels);
* no mooring or DP stiffness (surge, sway, yaw are free, first-order wave motion only).

The motion reference point (the rotation centre of the RAOs) is the centre of gravity: midship,
on the centre line and, with KG = T, on the waterline. ``vessel.crane_position`` is measured
from it (``docs/vessel.md``).

Run (needs ``pip install capytaine``, about 5 min on 2 cores)::

    python tools/supply_raos.py

Phases are converted from Capytaine's ``Re(X exp(-i omega t))`` to this package's convention
(response ``a |H| cos(omega t + phi + arg H)`` to ``eta = a cos(omega t + phi)`` at the
reference point): ``H = conj(X)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

L, B, T = 80.0, 18.0, 6.0
KG = 6.0
RHO, G = 1025.0, 9.81
ZETA_ROLL = 0.08
OMEGA = np.round(np.concatenate([np.arange(0.20, 1.5001, 0.05), np.arange(1.6, 2.6001, 0.1)]), 3)
HEADINGS_DEG = np.arange(0.0, 180.1, 30.0)
OUT = Path(__file__).resolve().parents[1] / "src/antiswing/models/data/supply_raos.csv"


def main() -> None:
    import capytaine as cpt
    import xarray as xr

    mesh = cpt.mesh_parallelepiped(
        size=(L, B, T), center=(0, 0, -T / 2), resolution=(48, 12, 4), missing_sides={"top"}
    )
    lid = mesh.generate_lid(z=mesh.lowest_lid_position(float(OMEGA.max())))
    cog = np.array([0.0, 0.0, KG - T])
    mass = RHO * L * B * T
    body = cpt.FloatingBody(
        mesh=mesh,
        lid_mesh=lid,
        dofs=cpt.rigid_body_dofs(rotation_center=cog),
        center_of_mass=cog,
        mass=mass,
        name="supply_box",
    )
    kxx, kyy, kzz = 0.35 * B, 0.25 * L, 0.26 * L
    body.inertia_matrix = body.add_dofs_labels_to_matrix(
        np.diag([mass, mass, mass, mass * kxx**2, mass * kyy**2, mass * kzz**2])
    )
    body.hydrostatic_stiffness = body.compute_hydrostatic_stiffness(rho=RHO, g=G)
    test = xr.Dataset(
        coords={
            "omega": OMEGA,
            "wave_direction": np.radians(HEADINGS_DEG),
            "radiating_dof": list(body.dofs),
            "water_depth": [np.inf],
            "rho": [RHO],
            "g": [G],
        }
    )
    ds = cpt.BEMSolver().fill_dataset(test, body, hydrostatics=True)
    c44 = float(ds.hydrostatic_stiffness.sel(influenced_dof="Roll", radiating_dof="Roll"))
    i44 = mass * kxx**2
    # roll natural frequency with the added mass at it (fixed point, two passes)
    wn = np.sqrt(c44 / i44)
    for _ in range(3):
        a44 = float(ds.added_mass.sel(radiating_dof="Roll", influenced_dof="Roll").interp(omega=wn))
        wn = np.sqrt(c44 / (i44 + a44))
    b_visc = 2 * ZETA_ROLL * np.sqrt(c44 * (i44 + a44))
    diss = np.zeros((6, 6))
    diss[3, 3] = b_visc
    rao = cpt.post_pro.rao(ds, dissipation=body.add_dofs_labels_to_matrix(diss))
    rao = rao.squeeze(drop=True).transpose("omega", "wave_direction", "radiating_dof")
    H = np.conj(rao.values)  # (F, H, 6), SI: m/m and rad/m
    dof_names = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    lines = [
        "# capytaine "
        f"{cpt.__version__} BEM, box hull L {L:g} m, B {B:g} m, T {T:g} m, KG {KG:g} m, "
        f"GM_T {float(body.transversal_metacentric_height):.2f} m, roll damping "
        f"{ZETA_ROLL:.0%} of critical (natural roll period {2 * np.pi / wn:.1f} s), zero speed, "
        "deep water; regenerate with tools/supply_raos.py",
        "# amplitudes m/m (surge, sway, heave) and deg/m (roll, pitch, yaw); phases deg, "
        "response a|H|cos(wt+phi+arg H) to eta = a cos(wt+phi) at the reference point",
        "omega_rad_s,heading_deg," + ",".join(f"{d}_amp,{d}_phase_deg" for d in dof_names),
    ]
    for i, w in enumerate(OMEGA):
        for j, h in enumerate(HEADINGS_DEG):
            cells = [f"{w:g}", f"{h:g}"]
            for k in range(6):
                amp = abs(H[i, j, k]) * (np.degrees(1.0) if k >= 3 else 1.0)
                ph = np.degrees(np.angle(H[i, j, k])) if amp > 1e-9 else 0.0
                cells += [f"{amp:.6g}", f"{ph:.4f}"]
            lines.append(",".join(cells))
    OUT.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {OUT} ({len(OMEGA)} frequencies x {len(HEADINGS_DEG)} headings)")


if __name__ == "__main__":
    main()
