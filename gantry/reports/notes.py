"""Explanations printed under the simulated settling-time tables in report.md.

The thesis's Tables 4.1-4.4 are measurements on the prototype robot; our
values come from simulation. These notes say, per table, which unmodeled
effects explain the differences (filled in from the simulation study; see
docs/report_notes.md for the evidence).
"""

TABLE_NOTES: dict[str, str] = {
    "4.1": "",
    "4.2": "",
    "4.3": "",
    "4.4": "",
}
