"""The command-line tools. The engine's arrays are tiny: one BLAS thread per process starts
numpy faster and keeps a sweep's workers from oversubscribing the cores."""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
