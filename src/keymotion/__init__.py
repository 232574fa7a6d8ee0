"""keymotion: learn key motions from unsegmented motion for role-reversal imitation.

The pipeline of Taniguchi et al. (2008), as specified in SPEC.md:

1. :class:`SARM` explains motion as switching linear AR regimes (§2).
2. :meth:`SARM.documents` writes each session as letters (§3).
3. :func:`extract_keywords` finds keyword n-grams without a dictionary (§4).
4. :func:`keyword_motion` turns a keyword back into a trajectory (§5).

:class:`KeyMotionLearner` runs 1–4 in one call.
"""

import os as _os

# numba's OpenMP workers spin while they wait. When other processes hold every core
# (parallel jobs, a CI runner), each parallel region of the E-step then waits for a
# descheduled spinner, and EM runs several times slower than on one thread
# (benchmarks/README.md, "Threads"). Workers that sleep while waiting avoid that. Set
# before any OpenMP runtime starts; a value the user set is kept.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .documents import Document, compress
from .keywords import Extraction, ExtractorConfig, WordList, extract_keywords, segment
from .motion import KeyMotion, keyword_motion, rollout
from .occurrences import Occurrence
from .pipeline import KeyMotionLearner
from .sarm import SARM, SarmParams

__all__ = [
    "SARM",
    "Document",
    "Extraction",
    "ExtractorConfig",
    "KeyMotion",
    "KeyMotionLearner",
    "Occurrence",
    "SarmParams",
    "WordList",
    "compress",
    "extract_keywords",
    "keyword_motion",
    "rollout",
    "segment",
]
__version__ = "0.1.0"
