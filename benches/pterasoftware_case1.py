"""Benchmark case 1 in PteraSoftware 5.1.0 (the reference peer), for `make bench-peer`.
NACA 0012 sections: the VLM meshes the mean camber line, which is flat.

Flat rectangular AR 4 wing (chord 1 m, span 4 m), 4 chordwise x 24 spanwise panels
(uniform), alpha 5 deg, U dt / c = 1/16, 152 steps from an impulsive start, static
geometry; once with the prescribed (rigid) wake and once with the free wake, each
after an untimed run of 8 steps (numba's compilation). Prints `peer_<wake>_ms_per_step = X` lines that bench-peer reads.
"""

import time

import pterasoftware as ps

SPEED = 10.0
CHORD = 1.0
STEPS = 152


def problem(steps=STEPS):
    wing = ps.geometry.wing.Wing(
        name="AR4",
        symmetric=True,
        symmetryNormal_G=(0.0, 1.0, 0.0),
        symmetryPoint_G_Cg=(0.0, 0.0, 0.0),
        num_chordwise_panels=4,
        chordwise_spacing="uniform",
        wing_cross_sections=[
            ps.geometry.wing_cross_section.WingCrossSection(
                airfoil=ps.geometry.airfoil.Airfoil(name="naca0012"),
                num_spanwise_panels=12,
                chord=CHORD,
                Lp_Wcsp_Lpp=(0.0, 0.0, 0.0),
                control_surface_symmetry_type="symmetric",
                spanwise_spacing="uniform",
            ),
            ps.geometry.wing_cross_section.WingCrossSection(
                airfoil=ps.geometry.airfoil.Airfoil(name="naca0012"),
                num_spanwise_panels=None,
                chord=CHORD,
                Lp_Wcsp_Lpp=(0.0, 2.0, 0.0),
                control_surface_symmetry_type="symmetric",
            ),
        ],
    )
    airplane = ps.geometry.airplane.Airplane(wings=[wing], name="rect_ar4")
    op = ps.operating_point.OperatingPoint(vCg__E=SPEED, alpha=5.0)
    csm = [
        ps.movements.wing_cross_section_movement.WingCrossSectionMovement(
            base_wing_cross_section=c
        )
        for c in wing.wing_cross_sections
    ]
    wm = ps.movements.wing_movement.WingMovement(
        base_wing=wing, wing_cross_section_movements=csm
    )
    am = ps.movements.airplane_movement.AirplaneMovement(
        base_airplane=airplane, wing_movements=[wm]
    )
    opm = ps.movements.operating_point_movement.OperatingPointMovement(
        base_operating_point=op
    )
    movement = ps.movements.movement.Movement(
        airplane_movements=[am],
        operating_point_movement=opm,
        delta_time=CHORD / (16.0 * SPEED),
        num_steps=steps,
    )
    return ps.problems.UnsteadyProblem(movement=movement)


def main():
    # PteraSoftware compiles its kernels with numba on first use (and may cache
    # them on disk): a short run of each wake model first, untimed, so that the
    # timed runs measure the solver and not the compiler, whatever the cache holds
    for prescribed in [True, False]:
        ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(
            problem(8)
        ).run(prescribed_wake=prescribed, calculate_streamlines=False, show_progress=False)
    for prescribed, label in [(True, "rigid"), (False, "free")]:
        solver = ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(
            problem()
        )
        t = time.perf_counter()
        solver.run(prescribed_wake=prescribed, calculate_streamlines=False, show_progress=False)
        per_step = (time.perf_counter() - t) / STEPS * 1e3
        print(f"peer_{label}_ms_per_step = {per_step:.4f}", flush=True)


if __name__ == "__main__":
    main()
