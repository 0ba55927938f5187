#!/usr/bin/env python3
"""Writes the SMT-LIB 2 queries in proofs/smt/ from one encoding of the monitor.

The queries are checked in; this script is how they are kept consistent with
each other. `gen_smt.py` rewrites them, `gen_smt.py --check` exits 1 when a
checked-in file differs from what it would write (a CTest test runs that).
THEOREM.md ("The SMT encoding") explains the encoding.
"""
import pathlib
import sys

SMT_DIR = pathlib.Path(__file__).resolve().parent / "smt"
OFFSETS = (-1, 0, 1)
TAG = {-1: "m", 0: "0", 1: "p"}


def num(n):
    return str(n) if n >= 0 else f"(- {-n})"


class Agent:
    """One agent: position (x, y), range r, action vector (u, v), motion model.

    model is "4", "8" or "sym" (a Boolean e<name>: true = 8-connected).
    """

    def __init__(self, name, model):
        self.n = name
        self.model = model
        self.x, self.y, self.r = f"x{name}", f"y{name}", f"r{name}"
        self.u, self.v = f"u{name}", f"v{name}"
        self.e = f"e{name}"

    def bit(self, prefix, u, v):
        return f"{prefix}{self.n}_{TAG[u]}{TAG[v]}"

    def model_text(self):
        return {"4": "4-connected", "8": "8-connected", "sym": "either (Boolean e%s)" % self.n}[self.model]


def comment(lines):
    return "".join(f"; {line}".rstrip() + "\n" for line in lines)


PRELUDE = """(set-logic QF_LIA)
(define-fun absv ((a Int)) Int (ite (>= a 0) a (- a)))
(define-fun maxv ((a Int) (b Int)) Int (ite (>= a b) a b))
(define-fun minv ((a Int) (b Int)) Int (ite (<= a b) a b))
(define-fun manhattan ((dx Int) (dy Int)) Int (+ (absv dx) (absv dy)))
(define-fun chebyshev ((dx Int) (dy Int)) Int (maxv (absv dx) (absv dy)))
; D_4 and D_8: the move vectors (stay, (0,0), is not a move).
(define-fun move4 ((u Int) (v Int)) Bool (= (manhattan u v) 1))
(define-fun move8 ((u Int) (v Int)) Bool (= (chebyshev u v) 1))
"""


def declare_agent(a, hazards=False):
    out = [f"; agent {a.n}: {a.model_text()}"]
    out.append(f"(declare-const {a.x} Int)")
    out.append(f"(declare-const {a.y} Int)")
    out.append(f"(declare-const {a.r} Int)")
    out.append(f"(assert (>= {a.r} 0))")
    out.append(f"(declare-const {a.u} Int)")
    out.append(f"(declare-const {a.v} Int)")
    if a.model == "sym":
        out.append(f"(declare-const {a.e} Bool)")
    # The map around the agent: F<n>_uv says whether cell p + (u, v) is free.
    for u in OFFSETS:
        for v in OFFSETS:
            out.append(f"(declare-const {a.bit('F', u, v)} Bool)")
    out.append(f"(assert {a.bit('F', 0, 0)}) ; the agent stands on a free cell")
    out.append(lookup(f"free{a.n}", a, "F"))
    if hazards:
        # Own hazards of the agent around it: Hb believed present at s (what the
        # monitor uses), Hs present at s, Hn present at the successor s'.
        for prefix in ("Hb", "Hs", "Hn"):
            for u in OFFSETS:
                for v in OFFSETS:
                    out.append(f"(declare-const {a.bit(prefix, u, v)} Bool)")
        for u in OFFSETS:
            for v in OFFSETS:
                out.append(f"(assert (=> {a.bit('Hn', u, v)} {a.bit('Hs', u, v)})) ; coins only disappear")
                out.append(f"(assert (=> {a.bit('Hs', u, v)} {a.bit('Hb', u, v)})) ; present => believed present")
        for prefix in ("Hb", "Hs", "Hn"):
            out.append(lookup(f"{prefix.lower()}{a.n}", a, prefix))
    if a.model == "4":
        move = "(move4 u v)"
        dist = "(manhattan dx dy)"
    elif a.model == "8":
        move = "(move8 u v)"
        dist = "(chebyshev dx dy)"
    else:
        move = f"(ite {a.e} (move8 u v) (move4 u v))"
        dist = f"(ite {a.e} (chebyshev dx dy) (manhattan dx dy))"
    out.append(f"(define-fun move{a.n} ((u Int) (v Int)) Bool {move})")
    out.append(f"(define-fun dist{a.n} ((dx Int) (dy Int)) Int {dist})")
    # A move is legal when its target is free and, if diagonal, both orthogonal
    # cells it passes are free (no corner cutting).
    out.append(
        f"(define-fun legal{a.n} ((u Int) (v Int)) Bool (and (move{a.n} u v) (free{a.n} u v)\n"
        f"  (=> (and (distinct u 0) (distinct v 0)) (and (free{a.n} u 0) (free{a.n} 0 v)))))"
    )
    # R(1 | p): p itself and the targets of the legal moves.
    out.append(
        f"(define-fun reach{a.n} ((qx Int) (qy Int)) Bool\n"
        f"  (or (and (= qx {a.x}) (= qy {a.y})) (legal{a.n} (- qx {a.x}) (- qy {a.y}))))"
    )
    out.append(f"(assert (or (and (= {a.u} 0) (= {a.v} 0)) (move{a.n} {a.u} {a.v}))) ; the action is stay or a move")
    return "\n".join(out) + "\n"


def lookup(fname, a, prefix):
    cases = " ".join(f"(and (= u {num(u)}) (= v {num(v)}) {a.bit(prefix, u, v)})" for u in OFFSETS for v in OFFSETS)
    return f"(define-fun {fname} ((u Int) (v Int)) Bool (or {cases}))"


def consistency(a, b):
    """Where a cell of a's 3x3 block is a cell of b's, the two bits agree."""
    out = [f"; one map: cell p{a.n} + w is cell p{b.n} + w' iff p{b.n} - p{a.n} = w - w'"]
    for u in OFFSETS:
        for v in OFFSETS:
            for u2 in OFFSETS:
                for v2 in OFFSETS:
                    out.append(
                        f"(assert (=> (and (= (- {b.x} {a.x}) {num(u - u2)}) (= (- {b.y} {a.y}) {num(v - v2)}))"
                        f" (= {a.bit('F', u, v)} {b.bit('F', u2, v2)})))"
                    )
    return "\n".join(out) + "\n"


def sees(a, b):
    return f"(define-fun sees_{a.n}{b.n} () Bool (<= (dist{a.n} (- {b.x} {a.x}) (- {b.y} {a.y})) {a.r}))\n"


def monitor(a, others, hazards=False):
    """varphi_a(o_a, (u, v)): stay, or a legal move whose target is not a
    believed-present own hazard and lies in no observed agent's R(1 | p)."""
    parts = [f"(legal{a.n} u v)"]
    if hazards:
        parts.append(f"(not (hb{a.n} u v))")
    for b in others:
        parts.append(f"(=> sees_{a.n}{b.n} (not (reach{b.n} (+ {a.x} u) (+ {a.y} v))))")
    body = "\n    ".join(parts)
    return f"(define-fun monitor{a.n} ((u Int) (v Int)) Bool\n  (or (and (= u 0) (= v 0))\n   (and {body})))\n"


def monitor_parked(a, parked, mobile=(), hazards=False):
    """varphi_a with the agents in `parked` flagged parked (docs/semantics.md,
    "Parked neighbours"): a parked neighbour forbids only its own cell, a
    mobile one its whole R(1 | p)."""
    parts = [f"(legal{a.n} u v)"]
    if hazards:
        parts.append(f"(not (hb{a.n} u v))")
    for b in parked:
        parts.append(f"(=> sees_{a.n}{b.n} (not (and (= (+ {a.x} u) {b.x}) (= (+ {a.y} v) {b.y}))))")
    for b in mobile:
        parts.append(f"(=> sees_{a.n}{b.n} (not (reach{b.n} (+ {a.x} u) (+ {a.y} v))))")
    body = "\n    ".join(parts)
    return f"(define-fun monitor{a.n} ((u Int) (v Int)) Bool\n  (or (and (= u 0) (= v 0))\n   (and {body})))\n"


# The direction rank of the precedence rule (docs/semantics.md, "The
# precedence rule"; pshield::direction_rank): E > S > W > N > SE > SW > NW > NE,
# 0 for anything else. RANK_VARIANTS holds the negative controls' wrong ranks.
RANK = """(define-fun rank ((u Int) (v Int)) Int
  (ite (and (= u 1) (= v 0)) 8 (ite (and (= u 0) (= v 1)) 7 (ite (and (= u (- 1)) (= v 0)) 6
  (ite (and (= u 0) (= v (- 1))) 5 (ite (and (= u 1) (= v 1)) 4 (ite (and (= u (- 1)) (= v 1)) 3
  (ite (and (= u (- 1)) (= v (- 1))) 2 (ite (and (= u 1) (= v (- 1))) 1 0)))))))))
"""
RANK_VARIANTS = {
    # every direction ranks equal: a tie lets both agents go
    "equal": "(define-fun rank_alt ((u Int) (v Int)) Int 0)\n",
    # the order reversed (what one agent computes in l5_negative_prec_inverted)
    "inverted": "(define-fun rank_alt ((u Int) (v Int)) Int (ite (= (rank u v) 0) 0 (- 9 (rank u v))))\n",
    # NW first, then the order of rank: a diagonal above the orthogonals
    "diagonal_first": "(define-fun rank_alt ((u Int) (v Int)) Int\n"
                      "  (ite (and (= u (- 1)) (= v (- 1))) 9 (rank u v)))\n",
}


def monitor_precedence(a, others, hazards=False, rank="rank"):
    """varphi_a under rule precedence: an observed mobile neighbour b forbids
    its own cell, and a cell t of R_b(1 | p_b) only when
    rank(t - p_b) > rank(t - p_a) = rank(u, v)."""
    parts = [f"(legal{a.n} u v)"]
    if hazards:
        parts.append(f"(not (hb{a.n} u v))")
    for b in others:
        t = f"(+ {a.x} u) (+ {a.y} v)"
        parts.append(
            f"(=> sees_{a.n}{b.n} (not (or (and (= (+ {a.x} u) {b.x}) (= (+ {a.y} v) {b.y}))\n"
            f"      (and (reach{b.n} {t}) (> ({rank} (- (+ {a.x} u) {b.x}) (- (+ {a.y} v) {b.y})) ({rank} u v))))))")
    body = "\n    ".join(parts)
    return f"(define-fun monitor{a.n} ((u Int) (v Int)) Bool\n  (or (and (= u 0) (= v 0))\n   (and {body})))\n"


def tx(a):
    return f"(+ {a.x} {a.u})"


def ty(a):
    return f"(+ {a.y} {a.v})"


def vertex(a, b):
    return f"(and (= {tx(a)} {tx(b)}) (= {ty(a)} {ty(b)}))"


def swap(a, b):
    return f"(and (= {tx(a)} {b.x}) (= {ty(a)} {b.y}) (= {tx(b)} {a.x}) (= {ty(b)} {a.y}))"


def midpoint(a, b):
    # Under linear interpolation both agents are at the same point at time 1/2.
    return (
        f"(and (= (+ {a.x} {a.x} {a.u}) (+ {b.x} {b.x} {b.u}))"
        f" (= (+ {a.y} {a.y} {a.v}) (+ {b.y} {b.y} {b.v})))"
    )


def kappa(a, b):
    """kappa(m_a, m_b): 3 if a is 4-connected and b 8-connected, else 2."""
    if a.model == "sym" or b.model == "sym":
        ea = a.e if a.model == "sym" else ("true" if a.model == "8" else "false")
        eb = b.e if b.model == "sym" else ("true" if b.model == "8" else "false")
        return f"(ite (and (not {ea}) {eb}) 3 2)"
    return "3" if (a.model, b.model) == ("4", "8") else "2"


def cond_s(a, b):
    """The sensing condition S(a, b) of L5."""
    return (
        f"(and (>= {a.r} 1) (>= {b.r} 1) (or (>= {a.r} {kappa(a, b)}) (>= {b.r} {kappa(b, a)})))"
    )


def goal_block(expr):
    return f"; BEGIN NEGATED LEMMA\n(assert {expr})\n; END NEGATED LEMMA\n"


def pair_file(header, a, b, condition, goal, negative, rule="paper", ranks=("rank", "rank"), variant=None):
    text = comment(header) + PRELUDE
    if rule == "precedence":
        text += RANK
        if variant:
            text += RANK_VARIANTS[variant]
    text += declare_agent(a) + declare_agent(b)
    text += consistency(a, b)
    text += f"(assert (not (and (= {a.x} {b.x}) (= {a.y} {b.y})))) ; distinct cells\n"
    text += sees(a, b) + sees(b, a)
    if rule == "precedence":
        text += "; the pair premise under rule precedence: each agent observes only the other, no hazard\n"
        text += monitor_precedence(a, [b], rank=ranks[0]) + monitor_precedence(b, [a], rank=ranks[1])
    else:
        text += "; the pair premise: each agent observes only the other, no hazard believed present\n"
        text += monitor(a, [b]) + monitor(b, [a])
    text += f"(assert (monitor{a.n} {a.u} {a.v}))\n(assert (monitor{b.n} {b.u} {b.v}))\n"
    text += f"(assert {condition}) ; CONDITION\n"
    text += goal_block(goal)
    text += "(check-sat)\n"
    if negative:
        text += "(get-model)\n"
    return text


PAIR_ENCODING = [
    "Encoding (THEOREM.md, \"The SMT encoding\"): positions are unbounded integers;",
    "an action is a vector (u, v), (0, 0) = stay; the map enters through the free",
    "bits of the 3x3 block around each agent, made consistent where the blocks",
    "overlap, so every model is a real map and every map is a model.",
]


def header(stem, lemma, claim, expect):
    lines = [f"{stem}.smt2: {lemma}.", *claim, *PAIR_ENCODING]
    if expect == "unsat":
        lines.append("Asserts the negation of the claim; expected answer: unsat.")
    else:
        lines.append("Expected answer: sat, and the model is a counterexample on a real map.")
    return lines


def build_pairs():
    files = {}
    same = lambda a, b: f"(and (>= (minv {a.r} {b.r}) 1) (>= (maxv {a.r} {b.r}) 2))"
    for m, label in (("4", "4conn"), ("8", "8conn")):
        i, j = Agent("i", m), Agent("j", m)
        metric = "Manhattan" if m == "4" else "Chebyshev"
        for kind, goal in (("vertex", vertex(i, j)), ("swap", swap(i, j))):
            stem = f"l5_{label}_{kind}"
            files[stem] = pair_file(
                header(stem, "THEOREM.md Lemma 5 (sensing condition), both agents " + f"{m}-connected",
                       [f"Claim: two shielded {m}-connected agents ({metric} sensing), each observing",
                        "only the other and believing no hazard present, with min(ri, rj) >= 1 and",
                        f"max(ri, rj) >= 2, never make a {kind}" + (" conflict." if kind == "vertex" else "."),
                        "This is half of the pair premise of Lemma 4 for this model pair."],
                       "unsat"),
                i, j, same(i, j), goal, False)
        for tag, cond, why in (
            ("rho11", f"(and (= {i.r} 1) (= {j.r} 1))", "e.g. two cells apart on a line, neither sees the other"),
            ("rho02", f"(and (= {i.r} 0) (= {j.r} 2))", "a blind agent walks into a neighbour that stays"),
        ):
            stem = f"l5_negative_{label}_{tag}"
            files[stem] = pair_file(
                header(stem, f"negative control for l5_{label}_vertex, THEOREM.md Proposition 6 (tightness)",
                       [f"The query of l5_{label}_vertex with the condition replaced by {cond}:",
                        f"a vertex conflict exists ({why})."],
                       "sat"),
                i, j, cond, vertex(i, j), True)

    i, j = Agent("i", "4"), Agent("j", "8")
    files["l5_mixed_vertex"] = pair_file(
        header("l5_mixed_vertex", "THEOREM.md Lemma 5 (sensing condition), mixed pair",
               ["Claim: a 4-connected agent i (Manhattan sensing) and an 8-connected agent j",
                "(Chebyshev sensing), shielded, each observing only the other, never make a",
                "vertex conflict when ri >= 1, rj >= 1 and (ri >= 3 or rj >= 2): condition S",
                "with kappa(4, 8) = 3 and kappa(8, 4) = 2. The weaker min >= 1, max >= 2 is not",
                "enough here (l5_negative_mixed_min1_max2)."],
               "unsat"),
        i, j, cond_s(i, j), vertex(i, j), False)
    files["l5_mixed_swap"] = pair_file(
        header("l5_mixed_swap", "THEOREM.md Lemma 5 (sensing condition), mixed pair, swaps",
               ["Claim: a 4-connected agent i and an 8-connected agent j, shielded, each",
                "observing only the other, never swap when min(ri, rj) >= 1 and",
                "max(ri, rj) >= 2 (implied by S, so S suffices)."],
               "unsat"),
        i, j, same(i, j), swap(i, j), False)
    for tag, cond, why in (
        ("rho11", f"(and (= {i.r} 1) (= {j.r} 1))", "e.g. two cells apart on a line, neither sees the other"),
        ("rho02", f"(and (= {i.r} 0) (= {j.r} 2))", "the blind 4-connected agent walks into j"),
        ("rho20", f"(and (= {i.r} 2) (= {j.r} 0))", "the blind 8-connected agent walks into i"),
        ("min1_max2", same(i, j),
         "min >= 1, max >= 2 is NOT enough for a mixed pair: ri = 2, rj = 1, pi = (0,0),\n"
         "; pj = (2,1), both step into (1,0); Manhattan 3 > 2 and Chebyshev 2 > 1"),
    ):
        stem = f"l5_negative_mixed_{tag}"
        files[stem] = pair_file(
            header(stem, "negative control for l5_mixed_vertex, THEOREM.md Proposition 6 (tightness)",
                   [f"The query of l5_mixed_vertex with the condition replaced by {cond}:",
                    f"a vertex conflict exists ({why})."],
                   "sat"),
            i, j, cond, vertex(i, j), True)

    i, j = Agent("i", "sym"), Agent("j", "sym")
    files["l5_general"] = pair_file(
        header("l5_general", "THEOREM.md Lemma 5 (sensing condition), all model pairs at once",
               ["Claim: two shielded agents, each 4- or 8-connected (Booleans ei, ej), each",
                "observing only the other and believing no hazard present, never make a",
                "vertex conflict or a swap under condition S(i, j)."],
               "unsat"),
        i, j, cond_s(i, j), f"(or {vertex(i, j)} {swap(i, j)})", False)
    crossing = f"(and {midpoint(i, j)} (not {swap(i, j)}))"
    files["l7_crossing"] = pair_file(
        header("l7_crossing", "THEOREM.md Lemma 7 (diagonal crossing)",
               ["Claim: two shielded agents, each 4- or 8-connected, each observing only the",
                "other, are never at the same point at time 1/2 of a step (moving along",
                "straight lines) when max(ri, rj) >= 1. Such a meeting is a swap or a",
                "diagonal crossing like (0,0)->(1,1) with (1,0)->(0,1)."],
               "unsat"),
        i, j, f"(>= (maxv {i.r} {j.r}) 1)", midpoint(i, j), False)
    files["l7_negative_crossing_blind"] = pair_file(
        header("l7_negative_crossing_blind", "negative control for l7_crossing, THEOREM.md Lemma 7",
               ["With ri = rj = 0 two agents cross diagonally: they meet at time 1/2 and the",
                "step is not a swap."],
               "sat"),
        i, j, f"(and (= {i.r} 0) (= {j.r} 0))", crossing, True)
    return files


def cond_p(a, b):
    """The sensing condition P(a, b) of Lemma 5p: both ranges at least 2."""
    return f"(and (>= {a.r} 2) (>= {b.r} 2))"


def build_precedence():
    files = {}
    crossing_note = "(Lemma 7p: so are diagonal crossings, with max(ri, rj) >= 1.)"
    for (mi, mj), label in ((("4", "4"), "4conn"), (("8", "8"), "8conn"), (("4", "8"), "mixed")):
        i, j = Agent("i", mi), Agent("j", mj)
        models = f"both {mi}-connected" if mi == mj else "a 4-connected i with an 8-connected j"
        for kind, goal in (("vertex", vertex(i, j)), ("swap", swap(i, j))):
            stem = f"l5_prec_{label}_{kind}"
            files[stem] = pair_file(
                header(stem, f"THEOREM.md Lemma 5p (precedence rule, sensing condition), {models}",
                       ["Claim: under rule precedence (a mobile neighbour forbids its own cell, and a",
                        "cell both could enter only when its own move there has the higher rank),",
                        "two shielded agents, each observing only the other and believing no hazard",
                        f"present, with ri >= 2 and rj >= 2, never make a {kind}" +
                        (" conflict." if kind == "vertex" else "."),
                        "This is half of the pair premise of Lemma 4 under the precedence rule."],
                       "unsat"),
                i, j, cond_p(i, j), goal, False, rule="precedence")
        for tag, cond, why in (
            ("rho21", f"(and (= {i.r} 2) (= {j.r} 1))",
             "j, two cells away and lower-ranked, does not see i; i sees j and outranks it"),
            ("rho12", f"(and (= {i.r} 1) (= {j.r} 2))", "the same with the roles exchanged"),
        ):
            stem = f"l5_negative_prec_{label}_{tag}"
            files[stem] = pair_file(
                header(stem, f"negative control for l5_prec_{label}_vertex, THEOREM.md Proposition 6p",
                       [f"The query of l5_prec_{label}_vertex with the condition replaced by {cond}:",
                        f"a vertex conflict exists ({why}). The paper rule is safe at these",
                        "ranges (Lemma 5); the precedence rule needs both ranges >= 2."],
                       "sat"),
                i, j, cond, vertex(i, j), True, rule="precedence")
    i, j = Agent("i", "sym"), Agent("j", "sym")
    files["l5_prec_general"] = pair_file(
        header("l5_prec_general", "THEOREM.md Lemma 5p (precedence rule), all model pairs at once",
               ["Claim: under rule precedence, two shielded agents, each 4- or 8-connected",
                "(Booleans ei, ej), each observing only the other, never make a vertex",
                "conflict or a swap when ri >= 2 and rj >= 2."],
               "unsat"),
        i, j, cond_p(i, j), f"(or {vertex(i, j)} {swap(i, j)})", False, rule="precedence")
    files["l7_prec_crossing"] = pair_file(
        header("l7_prec_crossing", "THEOREM.md Lemma 7p (diagonal crossing under rule precedence)",
               ["Claim: under rule precedence two shielded agents, each 4- or 8-connected, each",
                "observing only the other, never meet at time 1/2 of a step (a swap or a",
                "diagonal crossing) when max(ri, rj) >= 1: the competing move into each",
                "target is orthogonal, and orthogonal directions outrank diagonal ones."],
               "unsat"),
        i, j, f"(>= (maxv {i.r} {j.r}) 1)", midpoint(i, j), False, rule="precedence")
    for variant, what in (
        ("equal", ["Both agents rank every direction equal (a tie lets the mover go): two agents",
                   "that see each other both enter the cell between them, under ri, rj >= 2."]),
        ("inverted", ["Agent j computes the order reversed (the two agents disagree on the rank):",
                      "each thinks it outranks the other and both enter the cell, under ri, rj >= 2."]),
    ):
        stem = f"l5_negative_prec_{variant}_ranks"
        files[stem] = pair_file(
            header(stem, "negative control for l5_prec_general, THEOREM.md Lemma 5p",
                   [f"The query of l5_prec_general with the rank changed: {what[0]}", *what[1:],
                    "A vertex conflict exists: the rank must be one total order that both use."],
                   "sat"),
            i, j, cond_p(i, j), vertex(i, j), True, rule="precedence",
            ranks=("rank_alt", "rank_alt") if variant == "equal" else ("rank", "rank_alt"), variant=variant)
    i, j = Agent("i", "4"), Agent("j", "8")
    files["l5_negative_prec_mixed_diagonal_first"] = pair_file(
        header("l5_negative_prec_mixed_diagonal_first", "negative control for l5_prec_mixed_vertex, Lemma 5p",
               ["The query of l5_prec_mixed_vertex with an order in which a diagonal (NW) outranks",
                "the orthogonals, ri = rj = 2: the 4-connected i, lower-ranked than j's diagonal",
                "move and 3 Manhattan steps away (pi = (0,0), pj = (2,1), target (1,0)), does not",
                "see j. Orthogonal before diagonal is what makes ri >= 2 enough for i."],
               "sat"),
        i, j, f"(and (= {i.r} 2) (= {j.r} 2))", vertex(i, j), True, rule="precedence",
        ranks=("rank_alt", "rank_alt"), variant="diagonal_first")
    return files


def build_l1():
    i, j = Agent("i", "sym"), Agent("j", "sym")
    text = comment([
        "l1_backup.smt2: THEOREM.md Lemma 1 (backup action and single-agent safety).",
        "For agent i (4- or 8-connected, symbolic) observing a neighbour j (any model, any",
        "ranges), with any map and any own hazards: (a) varphi_i(o, stay) holds; (b) if i's",
        "cell is safe at s, then the cell i occupies after any allowed action (stay",
        "included) is free and holds no own hazard present at s', given that coins only",
        "disappear (Hn => Hs) and a present coin is believed present (Hs => Hb).",
        "Asserts the negation; expected answer: unsat.",
    ]) + PRELUDE
    text += declare_agent(i, hazards=True) + declare_agent(j)
    text += consistency(i, j)
    text += f"(assert (not (and (= {i.x} {j.x}) (= {i.y} {j.y}))))\n"
    text += sees(i, j) + monitor(i, [j], hazards=True)
    text += f"(assert (not (hsi 0 0))) ; i's cell is safe at s\n"
    text += goal_block(
        f"(or (not (monitori 0 0))\n"
        f"    (and (monitori {i.u} {i.v}) (not (and (freei {i.u} {i.v}) (not (hni {i.u} {i.v}))))))"
    )
    return text + "(check-sat)\n"


def build_l1_negative_stay():
    """The negative control of Remark 1s: a monitor that screens a proposed
    stay like a move (its target, the agent's own cell, must lie in no
    observed agent's reach) can refuse stay, so a policy that proposes stay
    would not be safe by Lemma 1 (a) alone."""
    text = build_l1()
    text = text.replace("l1_backup.smt2: THEOREM.md Lemma 1 (backup action and single-agent safety).",
                        "l1_negative_stay_screened.smt2: negative control for Remark 1s (THEOREM.md).\n"
                        "; The monitor of l1_backup with stay screened like a move (no unconditional\n"
                        "; first disjunct): then varphi_i(o, stay) can fail, so the action sets \"paper\"\n"
                        "; and \"with_stay\" would differ. The comment of l1_backup follows.", 1)
    text = text.replace("(define-fun monitori ((u Int) (v Int)) Bool\n  (or (and (= u 0) (= v 0))\n   (and ",
                        "(define-fun monitori ((u Int) (v Int)) Bool\n  (or false\n   (and "
                        "(or (and (= u 0) (= v 0)) (legali u v)) ", 1)
    text = text.replace("(legali u v)) (legali u v)", "(legali u v))", 1)
    # A believed hazard under i itself would refuse the screened stay too;
    # rule it out so that only the neighbour's reach can be the reason.
    text = text.replace("(assert (not (hsi 0 0))) ; i's cell is safe at s",
                        "(assert (not (hsi 0 0))) ; i's cell is safe at s\n(assert (not (hbi 0 0)))", 1)
    text = text.replace("Asserts the negation; expected answer: unsat.", "Expected answer: sat, with a model.")
    return text + "(get-model)\n"


def build_l2():
    i = Agent("i", "sym")
    nbrs = [Agent(str(k), "sym") for k in (1, 2, 3)]
    text = comment([
        "l2_monotonicity.smt2: THEOREM.md Lemma 2 (monotonicity), for up to three neighbours.",
        "Agent i (symbolic model) evaluates one action (ui, vi) twice: with observed set O",
        "(o_k) and believed-present hazards B (b_k at cells c_k), and with O' (oo_k) and",
        "B' (bb_k), where O is a subset of O' and B of B'. The assumed reach of neighbour",
        "k may over-approximate R_k(1 | p_k) by extra cells (w_k: the target is such a",
        "cell in the first evaluation, ww_k in the second, w_k => ww_k). Claim: allowed",
        "under (O', B') implies allowed under (O, B). Neighbours' maps are unconstrained",
        "(a superset of the real maps, which only makes the claim stronger).",
        "Asserts the negation; expected answer: unsat.",
    ]) + PRELUDE
    text += declare_agent(i)
    for k in nbrs:
        text += f"(declare-const x{k.n} Int)\n(declare-const y{k.n} Int)\n(declare-const e{k.n} Bool)\n"
        for u in OFFSETS:
            for v in OFFSETS:
                text += f"(declare-const {k.bit('F', u, v)} Bool)\n"
        text += lookup(f"free{k.n}", k, "F") + "\n"
        text += (f"(define-fun move{k.n} ((u Int) (v Int)) Bool (ite e{k.n} (move8 u v) (move4 u v)))\n"
                 f"(define-fun legal{k.n} ((u Int) (v Int)) Bool (and (move{k.n} u v) (free{k.n} u v)\n"
                 f"  (=> (and (distinct u 0) (distinct v 0)) (and (free{k.n} u 0) (free{k.n} 0 v)))))\n"
                 f"(define-fun reach{k.n} ((qx Int) (qy Int)) Bool\n"
                 f"  (or (and (= qx x{k.n}) (= qy y{k.n})) (legal{k.n} (- qx x{k.n}) (- qy y{k.n}))))\n")
        for var in ("o", "oo", "w", "ww", "b", "bb"):
            text += f"(declare-const {var}{k.n} Bool)\n"
        text += f"(declare-const cx{k.n} Int)\n(declare-const cy{k.n} Int)\n"
        text += f"(assert (=> o{k.n} oo{k.n}))\n(assert (=> w{k.n} ww{k.n}))\n(assert (=> b{k.n} bb{k.n}))\n"
    t = f"(+ xi ui) (+ yi vi)"

    def allowed(o, x, b):
        parts = ["(legali ui vi)"]
        for k in nbrs:
            parts.append(f"(not (and {b}{k.n} (= (+ xi ui) cx{k.n}) (= (+ yi vi) cy{k.n})))")
        for k in nbrs:
            parts.append(f"(=> {o}{k.n} (not (or (reach{k.n} {t}) {x}{k.n})))")
        return "(or (and (= ui 0) (= vi 0))\n   (and " + "\n    ".join(parts) + "))"

    text += f"(define-fun allowed_small () Bool\n  {allowed('o', 'w', 'b')})\n"
    text += f"(define-fun allowed_large () Bool\n  {allowed('oo', 'ww', 'bb')})\n"
    text += goal_block("(and allowed_large (not allowed_small))")
    return text + "(check-sat)\n"


def build_l2_negative():
    text = build_l2()
    text = text.replace("l2_monotonicity.smt2: THEOREM.md Lemma 2 (monotonicity), for up to three neighbours.",
                        "l2_negative_reversed.smt2: negative control for l2_monotonicity (THEOREM.md Lemma 2).\n"
                        "; The same query with the inclusions reversed (O' a subset of O, ...) is sat:\n"
                        "; observing fewer agents can allow more actions. The comment of l2_monotonicity follows.", 1)
    for var in ("o", "w", "b"):
        for k in (1, 2, 3):
            text = text.replace(f"(assert (=> {var}{k} {var}{var}{k}))", f"(assert (=> {var}{var}{k} {var}{k}))")
    text = text.replace("Asserts the negation; expected answer: unsat.", "Expected answer: sat, with a model.")
    return text + "(get-model)\n"


def build_step3():
    ags = [Agent(n, "sym") for n in ("i", "j", "k")]
    text = comment([
        "l4_step_three_agents.smt2: THEOREM.md Theorem 8 checked directly for N = 3, one step.",
        "Three shielded agents, each 4- or 8-connected (symbolic), each observing the other",
        "two, with own hazards (believed Hb, present Hs at s, present Hn at s'), any map,",
        "and the condition S of Lemma 5 for every pair. From a safe state, any joint",
        "allowed action gives a target tuple with no agent on a blocked cell or on a",
        "present own hazard, no vertex conflict and no swap. This re-checks the",
        "composition L1-L5 without going through the pair premise.",
        "Asserts the negation; expected answer: unsat.",
    ]) + PRELUDE
    for a in ags:
        text += declare_agent(a, hazards=True)
    for x in range(3):
        for y in range(x + 1, 3):
            a, b = ags[x], ags[y]
            text += consistency(a, b)
            text += f"(assert (not (and (= {a.x} {b.x}) (= {a.y} {b.y})))) ; s is safe: distinct cells\n"
    for a in ags:
        text += f"(assert (not (hs{a.n} 0 0))) ; s is safe: no present own hazard\n"
        for b in ags:
            if b is not a:
                text += sees(a, b)
    for a in ags:
        text += monitor(a, [b for b in ags if b is not a], hazards=True)
        text += f"(assert (monitor{a.n} {a.u} {a.v}))\n"
    conds = [cond_s(ags[x], ags[y]) for x in range(3) for y in range(x + 1, 3)]
    text += f"(assert (and {' '.join(conds)})) ; CONDITION\n"
    bad = [f"(not (and (free{a.n} {a.u} {a.v}) (not (hn{a.n} {a.u} {a.v}))))" for a in ags]
    for x in range(3):
        for y in range(x + 1, 3):
            bad.append(vertex(ags[x], ags[y]))
            bad.append(swap(ags[x], ags[y]))
    text += goal_block("(or " + "\n    ".join(bad) + ")")
    return text + "(check-sat)\n"


PARKED_CLAIM = [
    "A parked agent j (done under on_done \"stay\", parked \"static\") only stays:",
    "(uj, vj) = (0, 0). The other agent i, 4- or 8-connected (Boolean ei), observes",
    "only j, flagged parked, so its monitor forbids only j's cell; j's model (ej) is",
    "arbitrary.",
]


def parked_pair_file(header_lines, condition, *, stays=True, forbids_cell=True, negative=False):
    i, j = Agent("i", "sym"), Agent("j", "sym")
    text = comment(header_lines) + PRELUDE
    text += declare_agent(i) + declare_agent(j)
    text += consistency(i, j)
    text += f"(assert (not (and (= {i.x} {j.x}) (= {i.y} {j.y})))) ; distinct cells\n"
    text += sees(i, j)
    if forbids_cell:
        text += "; the parked pair premise: i observes only j, flagged parked; no hazard believed present\n"
        text += monitor_parked(i, [j])
    else:
        text += "; MUTANT: a parked neighbour forbids nothing, not even its own cell\n"
        text += monitor_parked(i, [])
    text += f"(assert (monitor{i.n} {i.u} {i.v}))\n"
    if stays:
        text += f"(assert (and (= {j.u} 0) (= {j.v} 0))) ; j is parked: its only action is stay\n"
    else:
        text += f"; MUTANT: the 'parked' j may still make any legal move\n"
        text += f"(assert (or (and (= {j.u} 0) (= {j.v} 0)) (legal{j.n} {j.u} {j.v})))\n"
    text += f"(assert {condition}) ; CONDITION\n"
    crossing = f"(and {midpoint(i, j)} (not {swap(i, j)}))"
    text += goal_block(f"(or {vertex(i, j)} {swap(i, j)} {crossing})")
    text += "(check-sat)\n"
    if negative:
        text += "(get-model)\n"
    return text


def build_parked():
    files = {}
    ri = "(>= ri 1)"
    files["l5_parked_pair"] = parked_pair_file(
        ["l5_parked_pair.smt2: THEOREM.md Lemma 5a (parked pair).", *PARKED_CLAIM,
         "Claim: with ri >= 1 the step has no vertex conflict, no swap and no diagonal",
         "crossing, on every map. (rj is not used: j does not move.)", *PAIR_ENCODING,
         "Asserts the negation of the claim; expected answer: unsat."],
        ri)
    files["l5_negative_parked_blind"] = parked_pair_file(
        ["l5_negative_parked_blind.smt2: negative control for l5_parked_pair (THEOREM.md Lemma 5a).",
         "The query of l5_parked_pair with the condition replaced by ri = 0: a blind agent",
         "walks into the parked one.", *PAIR_ENCODING,
         "Expected answer: sat, and the model is a counterexample on a real map."],
        "(= ri 0)", negative=True)
    i, j = Agent("i", "sym"), Agent("j", "sym")
    files["l5_negative_parked_forbids_nothing"] = parked_pair_file(
        ["l5_negative_parked_forbids_nothing.smt2: negative control for l5_parked_pair (THEOREM.md Lemma 5a).",
         "The query of l5_parked_pair with i's monitor changed: a parked neighbour forbids",
         "nothing, not even its own cell. Then i walks into it, whatever the ranges.", *PAIR_ENCODING,
         "Expected answer: sat, and the model is a counterexample on a real map."],
        f"(and {ri} {cond_s(i, j)})", forbids_cell=False, negative=True)
    files["l5_negative_parked_moves"] = parked_pair_file(
        ["l5_negative_parked_moves.smt2: negative control for l5_parked_pair (THEOREM.md Lemma 5a).",
         "The query of l5_parked_pair with the premise that j only stays dropped: a",
         "'parked' agent that can still move (any legal move). Forbidding only its cell",
         "is then unsafe even under the full sensing condition S: i steps next to j, j",
         "steps into the same cell.", *PAIR_ENCODING,
         "Expected answer: sat, and the model is a counterexample on a real map."],
        f"(and {ri} {cond_s(i, j)})", stays=False, negative=True)
    return files


def build_step3_parked():
    ags = [Agent(n, "sym") for n in ("i", "j", "k")]
    i, j, k = ags
    text = comment([
        "l4_step_three_agents_parked.smt2: THEOREM.md Lemma 4 with a parked agent, N = 3, one step.",
        "Agents i and j, each 4- or 8-connected (symbolic), are at work; k is parked",
        "(done under on_done \"stay\", parked \"static\"): it only stays, and i and j,",
        "observing it, forbid only its cell. i and j observe each other as mobile. Own",
        "hazards, beliefs and the map as in l4_step_three_agents. Condition: S(i, j),",
        "and ri >= 1, rj >= 1 for the pairs with k (Lemma 5a). From a safe state, any",
        "joint allowed action gives no agent on a blocked cell or a present own",
        "hazard, no vertex conflict and no swap.",
        "Asserts the negation; expected answer: unsat.",
    ]) + PRELUDE
    for a in ags:
        text += declare_agent(a, hazards=True)
    for x in range(3):
        for y in range(x + 1, 3):
            a, b = ags[x], ags[y]
            text += consistency(a, b)
            text += f"(assert (not (and (= {a.x} {b.x}) (= {a.y} {b.y})))) ; s is safe: distinct cells\n"
    for a in ags:
        text += f"(assert (not (hs{a.n} 0 0))) ; s is safe: no present own hazard\n"
    for a, others in ((i, (j, k)), (j, (i, k))):
        for b in others:
            text += sees(a, b)
    text += monitor_parked(i, [k], [j], hazards=True) + f"(assert (monitori {i.u} {i.v}))\n"
    text += monitor_parked(j, [k], [i], hazards=True) + f"(assert (monitorj {j.u} {j.v}))\n"
    text += f"(assert (and (= {k.u} 0) (= {k.v} 0))) ; k is parked: its only action is stay\n"
    text += f"(assert (and {cond_s(i, j)} (>= ri 1) (>= rj 1))) ; CONDITION\n"
    bad = [f"(not (and (free{a.n} {a.u} {a.v}) (not (hn{a.n} {a.u} {a.v}))))" for a in ags]
    for x in range(3):
        for y in range(x + 1, 3):
            bad.append(vertex(ags[x], ags[y]))
            bad.append(swap(ags[x], ags[y]))
    text += goal_block("(or " + "\n    ".join(bad) + ")")
    return text + "(check-sat)\n"


def build_all():
    files = {"l1_backup": build_l1(), "l1_negative_stay_screened": build_l1_negative_stay(),
             "l2_monotonicity": build_l2(), "l2_negative_reversed": build_l2_negative(),
             "l4_step_three_agents": build_step3()}
    files.update(build_pairs())
    files.update(build_parked())
    files["l4_step_three_agents_parked"] = build_step3_parked()
    files.update(build_precedence())
    return files


def main(argv):
    check = argv[1:] == ["--check"]
    if argv[1:] and not check:
        print("usage: gen_smt.py [--check]", file=sys.stderr)
        return 2
    files = build_all()
    stale = []
    for stem, text in sorted(files.items()):
        path = SMT_DIR / f"{stem}.smt2"
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(path.name)
        else:
            SMT_DIR.mkdir(exist_ok=True)
            path.write_text(text)
    extra = sorted(p.name for p in SMT_DIR.glob("*.smt2") if p.stem not in files)
    if check and (stale or extra):
        for name in stale:
            print(f"gen_smt: {name} differs from what gen_smt.py writes; run proofs/gen_smt.py", file=sys.stderr)
        for name in extra:
            print(f"gen_smt: {name} is not written by gen_smt.py", file=sys.stderr)
        return 1
    if not check:
        for name in extra:
            print(f"gen_smt: warning: {name} is not written by gen_smt.py", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
