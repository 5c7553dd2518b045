#!/usr/bin/env python3
"""Reproduces the thesis' Tables 2.7 (attitude) and 2.8 (stabilisation): the tendon tension each
craft needs, with its cable and boom displacement, from `mission_check` jobs on a server.

    python3 clients/python/examples/thesis_tables_2_7_2_8.py [--server URL] [--csv]

With include_transverse_force false (the thesis' apparent model, see docs/kinds/mission_check.md) the tensions come
within 1.3 % of the thesis; drop that line to see the default model's (higher) numbers."""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import cablessail_client as cs  # noqa: E402

# Thesis Tables 2.7/2.8: required tension (N), cable displacement (m), boom displacement (m).
THESIS = {
    ("solar_cruiser", "attitude"): (84.5198, 0.0123, 8.0087),
    ("solar_polar_imager", "attitude"): (66.6000, 0.0233, 25.0591),
    ("solar_cruiser", "stabilization"): (32.4776, 0.0045, 3.1327),
    ("solar_polar_imager", "stabilization"): (15.8028, 0.0046, 6.3643),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--server", default=None, help="default: $CABLESSAIL_SERVER or :8080")
    parser.add_argument("--csv", action="store_true", help="print CSV instead of a text table")
    args = parser.parse_args()
    client = cs.Client(args.server)
    jobs = {}
    for craft, control in THESIS:  # submit all four, then wait: they run in parallel
        jobs[(craft, control)] = client.submit(
            "mission_check",
            {"spacecraft": craft, "control": control, "include_transverse_force": False},
            tags=["table-2.7" if control == "attitude" else "table-2.8"])
    rows = []
    for key, job in jobs.items():
        r = client.result(client.wait(job, timeout_s=300))
        t, c, b = THESIS[key]
        rows.append({
            "table": "2.7" if key[1] == "attitude" else "2.8", "craft": key[0],
            "tension_n": round(r["required_tension_n"], 3), "thesis_tension_n": t,
            "tension_diff_pct": round(100 * (r["required_tension_n"] / t - 1), 2),
            "cable_displacement_m": round(r["cable_displacement_m"], 5), "thesis_cable_m": c,
            "boom_displacement_m": round(r["boom_displacement_m"], 3), "thesis_boom_m": b,
            "binding_case": r["binding"] if isinstance(r["binding"], str) else str(r["binding"]),
        })
    if args.csv:
        sys.stdout.write(cs.rows_to_csv(rows))
        return
    columns = list(rows[0])
    widths = [max(len(c), *(len(str(row[c])) for row in rows)) for c in columns]
    print("  ".join(c.ljust(w) for c, w in zip(columns, widths)))
    for row in rows:
        print("  ".join(str(row[c]).ljust(w) for c, w in zip(columns, widths)))


if __name__ == "__main__":
    main()
