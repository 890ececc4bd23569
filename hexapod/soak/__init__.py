"""``hexapod soak``: a crowd drives a running demo for N minutes while the processes are
measured once a minute (docs/soak.md)."""
