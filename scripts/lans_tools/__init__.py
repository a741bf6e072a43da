"""Tooling around lans-train: sweeps of run directories (lans-sweep), the paper's report (lans-report) and
sensor logs (lans-log2csv).

Modules:
    sweepfile  -- reads and validates a sweep file (TOML) into cells
    rundir     -- reads one run directory (config.txt, metrics.csv, diagnostics.json or .txt, robustness.csv)
    cellrun    -- runs one cell's lans-train steps with its logs in the cell directory
    local      -- the local backend: every unfinished cell, one after the other
    slurm      -- the Slurm backend: one sbatch array script, one task per unfinished cell
    stats      -- mean, std, seeded bootstrap confidence interval, interquartile mean
    paper      -- the paper's Table 1, transcribed
    figures    -- Fig. 2, Fig. 3 and robustness plots
    report     -- lans-report: Table 1, figures and report.md from a tree of run directories
    mcap       -- reads the messages of an MCAP file (lans-log2csv)
    readout    -- the main job's summary: Table 1, the returns across A[omega] and a line reading each
"""
