"""``brakesqueal disc-brake FILE --out DIR [--convergence]``: the CEA study of a disc-brake scenario
(:mod:`brakesqueal.studies.disc_brake.run`), or the convergence table
(:mod:`brakesqueal.studies.disc_brake.convergence`)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["cmd_disc_brake"]


def cmd_disc_brake(args) -> int:
    """Run the study and print the unstable modes: frequency [Hz], real part [1/s] and the
    participation of disc and pads [%] of each.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments: ``file`` (disc-brake scenario TOML), ``out`` (output folder),
        ``convergence`` (write and print the convergence table instead).

    Returns
    -------
    int
        Exit status: 0.
    """
    from ..scenario.disc_brake import load_disc_brake_scenario
    from ..studies.disc_brake.run import run_disc_brake

    sc = load_disc_brake_scenario(args.file)
    if args.convergence:
        from ..studies.disc_brake.convergence import run_convergence

        run_convergence(sc, args.out)
        print((Path(args.out) / "convergence.md").read_text())
        print(f"results in {args.out}")
        return 0
    s = run_disc_brake(sc, args.out)
    cea = s["cea"]
    print(
        f"{sc.name}: {cea['brake']['contact_nodes']} contact nodes ({cea['brake']['active_nodes']} in contact), "
        f"clamp {s['clamp_force_N']:.0f} N, mu = {cea['friction_coefficient']:g}: "
        f"{cea['unstable_count']} unstable mode(s)"
    )
    for m in cea["unstable_modes"]:
        part = ", ".join(f"{b} {100 * v:.0f}%" for b, v in m["participation"].items())
        print(f"  {m['frequency_hz']:9.1f} Hz  Re = {m['real_part_per_s']:8.2f} 1/s  ({part})")
    print(f"results in {args.out}")
    return 0
