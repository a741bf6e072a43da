"""The plain-words verdicts of lans-report's tables: what our seeds say against the paper's sign of a
difference (read from the Welch interval), its direction of a spread (the F interval, which assumes
normal returns, beside a permutation test, which does not), and whether a method left its untrained
return."""

from __future__ import annotations

import math

from . import paper
from .stats import permutation_p_floor

# When a run has left its untrained return (rundir.left_untrained), in the report's words.
LEFT = ("one of its K evaluations after the untrained one beat it by Welch's t over their episodes above "
        "Student's t at 1 − 0.05/K, docs/paper-readings.md §21")
# The level a distribution-free p must reach for a spread verdict to count as settled.
ALPHA = 0.05


def _sign(x: float) -> int:
    return (x > 0) - (x < 0)


def sign_verdict(same: bool | None, low: float, high: float, leader: str) -> tuple[bool, str]:
    """(decided, verdict) of our difference against the paper's sign: whether the point estimate has it
    (`same`; None where the paper has a tie), and whether the Welch interval [low, high] leaves out 0:
    only then do the seeds point to a sign (`leader`: the method ahead, named where the paper has a
    tie). Without an interval (fewer than two seeds a side) nothing is decided."""
    head = "the paper has a tie" if same is None else "agrees on the sign" if same else "the opposite sign"
    if math.isnan(low) or math.isnan(high):
        return False, f"{head}; too few seeds for a Welch interval (it needs two a side): nothing is decided"
    if low > 0 or high < 0:
        point = f"these seeds put {leader} ahead" if same is None else "the sign these seeds point to"
        return True, f"{head}; the Welch interval leaves out 0: {point}"
    return False, f"{head}; the seeds do not separate them (the Welch interval includes 0)"


def stuck_suffix(not_learned: list[str]) -> str:
    """What a LANS − GRU+SAC verdict adds when one or both methods never left the untrained return."""
    if len(not_learned) >= 2:
        return "; neither method left the untrained return"
    if not_learned:
        return f"; {paper.method_label(not_learned[0])} never left the untrained return"
    return ""


def regulariser_verdict(difference: float, low: float, high: float, other_seeds: int, claim_sign: int,
                        method: str, left: int, gru_sac_left: int | None = None) -> tuple[bool, str]:
    """(decided, verdict) of LANS − `method` against the paper's claimed sign, read like the ordering
    against GRU+SAC (sign_verdict), and how many of the method's `other_seeds` runs (`left`) left the
    untrained return: the paper's "fail to learn" is about the method alone, whatever LANS did.
    `gru_sac_left`: how many of the task's GRU+SAC runs did (None without any); when neither did, the
    budget is as likely the cause as the regulariser, and the verdict says so."""
    ours = _sign(difference)
    label = paper.method_label(method)
    decided, verdict = sign_verdict(None if claim_sign == 0 else ours == claim_sign, low, high,
                                    "LANS" if ours > 0 else label)
    if left == 0:
        verdict += f"; {label} never left the untrained return" + (", nor did GRU+SAC" if gru_sac_left == 0 else "")
    else:
        verdict += f"; {label} left the untrained return in {left} of {other_seeds} runs"
    return decided, verdict


def p_words(p: float, floor: float, n: int, m: int) -> str:
    """A permutation p, and when it is the floor, that it is the smallest n and m seeds allow."""
    text = f"p = {p:.2g}"
    if p <= floor * (1 + 1e-9):
        text += f", the smallest {n} and {m} seeds allow" if n != m else f", the smallest {n} seeds a side allow"
    return text


def spread_verdict(paper_smaller: str, ours_smaller: str, low: float, high: float, permutation_p: float,
                   n: int, m: int) -> tuple[bool, bool, str]:
    """(decided if returns are normal, decided, verdict) of LANS's spread over GRU+SAC's against the
    paper's direction (`paper_smaller`, `ours_smaller`: "lans", "gru_sac" or "tie"; `ours_smaller` empty
    without a ratio). The F interval [low, high] is exact only for normally distributed returns, which
    seeds that learn beside seeds that do not are not; the permutation test of the log ratio
    (stats.spread_permutation_p) does without that assumption. Settled only when both leave out "no
    difference": the F interval 1, the permutation test at p ≤ ALPHA."""
    if not ours_smaller:
        return False, False, "a spread needs two seeds a side (and GRU+SAC's not 0)"
    if paper_smaller == "tie":
        head = "the paper has a tie; " + ("ours too" if ours_smaller == "tie"
                                          else f"{paper.method_label(ours_smaller)} spreads less here")
    else:
        head = "agrees on the direction" if ours_smaller == paper_smaller else "the opposite direction"
    if_normal = low > 1 or high < 1
    free = not math.isnan(permutation_p) and permutation_p <= ALPHA
    perm = ("the permutation test, which does not assume normal returns, gives "
            + p_words(permutation_p, permutation_p_floor(n, m), n, m))
    if if_normal and free:
        return True, True, f"{head}; settled: the F interval leaves out 1 and {perm}"
    if if_normal:
        return True, False, f"{head}; the F interval leaves out 1 only if returns are normal; {perm}: not settled"
    if free:
        return False, False, f"{head}; {perm}, but the F interval includes 1: not settled"
    return False, False, f"{head}; not settled: the F interval includes 1 even for normal returns ({perm})"
