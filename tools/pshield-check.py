#!/usr/bin/env python3
"""pshield-check: an independent checker of pshield certificates.

    python3 tools/pshield-check.py CERT SCENARIO [--max-states N]
                                   [--parked static|mobile] [--rule paper|precedence]
                                   [--map-path DIR]...

Written from docs/semantics.md ("semantics" below), docs/verification.md and
docs/formats/*.md alone; it shares no code with the C++ (its own scenario
loader, motion models, shield, step function, breadth-first search and
compositional pair checks). Standard library only.

Exit codes: 0 every claim holds; 1 a claim is wrong (one line names it, with
the certificate's value and the value found); 2 bad input (pshield.check.E001
unreadable or malformed file, E002 unsupported feature, E003 a certificate for
another scenario or other options); 3 beyond the limit (the exhaustive search
would pass more than --max-states joint states, default 10^6).
"""

import hashlib
import itertools
import json
import os
import sys
import time

MAX_FILE_BYTES = 64 << 20


class BadInput(Exception):
    """Exit 2: the input cannot be checked (docs/errors.md, pshield.check.E001-E003)."""

    id = "pshield.check.E001"  # unreadable or malformed file, invalid scenario


class Unsupported(BadInput):
    id = "pshield.check.E002"  # a feature this checker does not implement


class Stale(BadInput):
    id = "pshield.check.E003"  # a certificate for another scenario or other options


class Beyond(Exception):
    """Exit 3: the instance is beyond what this checker re-checks."""


class Wrong(Exception):
    """Exit 1: a claim of the certificate is wrong."""

    def __init__(self, claim, expected, found):
        super().__init__(f"wrong claim {claim}: the certificate says {expected}, found {found}")


# ---------------------------------------------------------------- input files

def read_json(path):
    """Parse a JSON file strictly: size-bounded, no duplicate keys, no NaN."""

    def no_duplicates(pairs):
        obj = {}
        for key, value in pairs:
            if key in obj:
                raise BadInput(f"{path}: key {key!r} given twice in one object")
            obj[key] = value
        return obj

    def no_constant(name):
        raise BadInput(f"{path}: {name} is not JSON")

    def finite(text):
        value = float(text)
        if value in (float("inf"), float("-inf")):
            raise BadInput(f"{path}: the number {text[:20]} overflows a double")
        return value

    text = read_text(path)
    try:
        return json.loads(text, object_pairs_hook=no_duplicates, parse_constant=no_constant,
                          parse_float=finite)
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}:{e.lineno}:{e.colno}: malformed JSON: {e.msg}") from None
    except RecursionError:
        raise BadInput(f"{path}: JSON nested too deeply") from None


def check_name(name, where):
    """docs/formats/scenario.md: a name holds no control character."""
    if any(ord(c) < 0x20 or 0x7F <= ord(c) < 0xA0 for c in name):
        raise BadInput(f"{where}: a name with a control character")
    return name


def read_text(path):
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise BadInput(f"{path}: larger than {MAX_FILE_BYTES} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise BadInput(f"{path}: not UTF-8") from None


def field(obj, key, where, kind, default=None, required=False):
    """One field of a JSON object, type-checked (bool is not an integer)."""
    if key not in obj:
        if required:
            raise BadInput(f"{where}: missing field {key!r}")
        return default
    value = obj[key]
    ok = {
        "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "num": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
        "str": lambda v: isinstance(v, str),
        "bool": lambda v: isinstance(v, bool),
        "list": lambda v: isinstance(v, list),
        "obj": lambda v: isinstance(v, dict),
    }[kind](value)
    if not ok:
        raise BadInput(f"{where}/{key}: expected {kind}, got {json.dumps(value)[:40]}")
    return value


def only_keys(obj, allowed, where):
    if not isinstance(obj, dict):
        raise BadInput(f"{where}: expected an object")
    for key in obj:
        if key not in allowed:
            raise BadInput(f"{where}: unknown field {key!r}")


def find_file(name, scenario_dir, map_path):
    """docs/formats/scenario.md, "Where map files are found"."""
    if os.path.isabs(name):
        places = [name]
    else:
        dirs = [scenario_dir] + list(map_path)
        dirs += [d for d in os.environ.get("PSHIELD_MAP_PATH", "").split(":") if d]
        places = [os.path.join(d, name) for d in dirs]
    for place in places:
        if os.path.isfile(place):
            return place
    raise BadInput(f"{name}: not found (tried {', '.join(places)})")


# ---------------------------------------------------------------- the grid

FREE_GLYPHS = set(".GS")
INLINE_BLOCKED = set("#@OTW")
MAX_SIDE, MAX_CELLS = 32768, 1 << 26


class Grid:
    """Semantics, "Grid and coordinates": cell [x, y] has index y * width + x."""

    def __init__(self, rows):
        self.height, self.width = len(rows), len(rows[0])
        self.free = [c in FREE_GLYPHS for row in rows for c in row]

    def is_free(self, x, y):
        """Everything outside the rectangle counts as blocked."""
        return 0 <= x < self.width and 0 <= y < self.height and self.free[y * self.width + x]

    def xy(self, cell):
        return cell % self.width, cell // self.width

    def digest_text(self):
        """certificate.md, `map_sha256`: "<w>x<h>\\n", then every row in ./@ and "\\n"."""
        rows = ["".join("." if self.free[y * self.width + x] else "@" for x in range(self.width))
                for y in range(self.height)]
        return f"{self.width}x{self.height}\n" + "".join(r + "\n" for r in rows), rows


def check_size(width, height, where):
    if width < 1 or height < 1 or width > MAX_SIDE or height > MAX_SIDE or width * height > MAX_CELLS:
        raise BadInput(f"{where}: a {width} x {height} map is beyond 32768 per side or 2^26 cells")


def inline_rows(rows, where):
    """Semantics, "Grid and coordinates": inline rows accept only . G S # @ O T W."""
    if not rows or not all(isinstance(r, str) and r for r in rows):
        raise BadInput(f"{where}: rows must be non-empty strings")
    if len({len(r) for r in rows}) != 1:
        raise BadInput(f"{where}: ragged rows")
    check_size(len(rows[0]), len(rows), where)
    for y, row in enumerate(rows):
        bad = [c for c in row if c not in FREE_GLYPHS and c not in INLINE_BLOCKED]
        if bad:
            raise BadInput(f"{where}/{y}: character {bad[0]!r} is not a map glyph")
    return rows


def movingai_rows(path):
    """A MovingAI .map (scenario.md, `map`): header keys in any order, `type` optional,
    CRLF and trailing blank lines accepted; every glyph but . G S is blocked."""
    lines = read_text(path).replace("\r\n", "\n").split("\n")
    header, i = {}, 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) != 2 or parts[0] not in ("type", "height", "width") or parts[0] in header:
            raise BadInput(f"{path}:{i + 1}: bad header line")
        header[parts[0]] = parts[1]
        i += 1
    try:
        width, height = int(header["width"]), int(header["height"])
    except (KeyError, ValueError):
        raise BadInput(f"{path}: the header needs integer width and height") from None
    check_size(width, height, path)
    rows = lines[i + 1:]
    while rows and rows[-1] == "":
        rows.pop()
    if len(rows) != height or any(len(r) != width for r in rows):
        raise BadInput(f"{path}: expected {height} rows of {width} cells")
    return rows


# ---------------------------------------------------------------- motion

ORTHOGONAL = {"up": (0, -1), "down": (0, 1), "left": (-1, 0), "right": (1, 0)}
DIAGONAL = {"up_left": (-1, -1), "up_right": (1, -1), "down_left": (-1, 1), "down_right": (1, 1)}
MODELS = {"4-connected": ORTHOGONAL, "8-connected": {**ORTHOGONAL, **DIAGONAL}}
ACTIONS = ["stay", *ORTHOGONAL, *DIAGONAL]

# Semantics, "The precedence rule", item 1: E > S > W > N > SE > SW > NW > NE.
RANK = {(1, 0): 8, (0, 1): 7, (-1, 0): 6, (0, -1): 5, (1, 1): 4, (-1, 1): 3, (-1, -1): 2, (1, -1): 1}


def distance(model, a, b):
    """Semantics, "Motion models": Manhattan for 4-connected, Chebyshev for 8-connected."""
    dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
    return dx + dy if model == "4-connected" else max(dx, dy)


class Motion:
    """Semantics, "Motion models and the corner rule": T_i(p, a) and R_i(1 | p)."""

    def __init__(self, grid):
        self.grid = grid
        self.cache = {}

    def target(self, model, cell, action):
        """T_i(p, a): the cell reached, or None when the move is impossible (off the
        map, blocked, a diagonal cutting a blocked corner, or not in the model)."""
        if action == "stay":
            return cell
        if action not in MODELS[model]:
            return None
        dx, dy = MODELS[model][action]
        x, y = self.grid.xy(cell)
        if not self.grid.is_free(x + dx, y + dy):
            return None
        if dx and dy and not (self.grid.is_free(x + dx, y) and self.grid.is_free(x, y + dy)):
            return None
        return (y + dy) * self.grid.width + x + dx

    def moves(self, model, cell):
        """[(action, T(p, action))] for the defined moves of `model` from `cell`."""
        key = (model, cell)
        if key not in self.cache:
            out = [(a, self.target(model, cell, a)) for a in MODELS[model]]
            self.cache[key] = [(a, t) for a, t in out if t is not None]
        return self.cache[key]

    def reach(self, model, cell):
        """R(1 | p): p and every defined T(p, a)."""
        return {cell} | {t for _, t in self.moves(model, cell)}


# ---------------------------------------------------------------- scenario

class Agent:
    def __init__(self, name, start, goal, colour, rho, motion, shielded):
        self.name, self.start, self.goal, self.colour = name, start, goal, colour
        self.rho, self.motion, self.shielded = rho, motion, shielded


def cell_of(grid, xy, where):
    if (not isinstance(xy, list) or len(xy) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in xy)):
        raise BadInput(f"{where}: expected [x, y] with integers")
    if not grid.is_free(*xy):
        raise BadInput(f"{where}: {xy} is off the map or a blocked cell")
    return xy[1] * grid.width + xy[0]


COLOURS = ["red", "green", "blue", "purple", "yellow", "grey"]
REWARDS = {"goal": 100, "coin": 100, "step": -1, "collision": -10, "obstacle": -100, "wrong_coin": -100}


class Scenario:
    """A pshield-scenario/1 (docs/formats/scenario.md); floor plans are refused."""

    def __init__(self, path, map_path, parked=None, rule=None):
        s = read_json(path)
        only_keys(s, {"format", "name", "map", "agents", "agents_from", "coins", "rewards",
                      "episode", "shield"}, path)
        if field(s, "format", path, "str", required=True) != "pshield-scenario/1":
            raise BadInput(f"{path}/format: not pshield-scenario/1")
        self.name = check_name(field(s, "name", path, "str", required=True), f"{path}: /name")
        if not self.name:
            raise BadInput(f"{path}/name: empty")
        here = os.path.dirname(os.path.abspath(path))
        m = field(s, "map", path, "obj", required=True)
        only_keys(m, {"rows", "file", "floorplan"}, f"{path}/map")
        if len(m) != 1:
            raise BadInput(f"{path}/map: give exactly one of rows, file, floorplan")
        if "floorplan" in m:
            raise Unsupported(f"{path}/map/floorplan: unsupported by this checker (it does not rasterise floor plans)")
        if "rows" in m:
            rows = inline_rows(field(m, "rows", f"{path}/map", "list"), f"{path}/map/rows")
        else:
            rows = movingai_rows(find_file(field(m, "file", f"{path}/map", "str"), here, map_path))
        self.grid = Grid(rows)
        self.coins = []
        for j, c in enumerate(field(s, "coins", path, "list", [])):
            where = f"{path}/coins/{j}"
            only_keys(c, {"at", "color"}, where)
            colour = field(c, "color", where, "str", required=True)
            if colour not in COLOURS:
                raise BadInput(f"{where}/color: {colour!r} is not a colour")
            self.coins.append((cell_of(self.grid, field(c, "at", where, "list", required=True),
                                       f"{where}/at"), colour))
        if len({c for c, _ in self.coins}) != len(self.coins):
            raise BadInput(f"{path}/coins: two coins on one cell")
        if ("agents" in s) == ("agents_from" in s):
            raise BadInput(f"{path}: give exactly one of agents, agents_from")
        self.agents = self.load_agents(s, path, here, map_path)
        if len({a.name for a in self.agents}) != len(self.agents):
            raise BadInput(f"{path}/agents: two agents share a name")
        if len({a.start for a in self.agents}) != len(self.agents):
            raise BadInput(f"{path}/agents: two agents share a start")
        coin_cells = {c for c, _ in self.coins}
        for a in self.agents:
            if a.start in coin_cells:
                raise BadInput(f"{path}: agent {a.name!r} starts on a coin")
            if a.colour is not None and all(col != a.colour for _, col in self.coins):
                raise BadInput(f"{path}: agent {a.name!r} collects {a.colour}, and no coin has it")
        self.check_reachable(path)
        rewards = field(s, "rewards", path, "obj", {})
        only_keys(rewards, set(REWARDS), f"{path}/rewards")
        self.rewards = {k: float(field(rewards, k, f"{path}/rewards", "num", v)) for k, v in REWARDS.items()}
        ep = field(s, "episode", path, "obj", {})
        only_keys(ep, {"max_steps", "on_done", "actions"}, f"{path}/episode")
        self.max_steps = field(ep, "max_steps", f"{path}/episode", "int", 200)
        self.on_done = field(ep, "on_done", f"{path}/episode", "str", "stay")
        # What policies propose; the composed system is the same under both (semantics "Actions").
        self.actions = field(ep, "actions", f"{path}/episode", "str", "paper")
        sh = field(s, "shield", path, "obj", {})
        only_keys(sh, {"k_stat", "k_dyna", "parked", "rule"}, f"{path}/shield")
        self.k_stat = field(sh, "k_stat", f"{path}/shield", "int", 7)
        self.k_dyna = field(sh, "k_dyna", f"{path}/shield", "int", 2)
        self.parked = parked or field(sh, "parked", f"{path}/shield", "str", "static")
        self.rule = rule or field(sh, "rule", f"{path}/shield", "str", "paper")
        if not 1 <= self.max_steps <= 10**7 or not 1 <= self.k_stat <= 64 or not 1 <= self.k_dyna <= 64:
            raise BadInput(f"{path}: max_steps, k_stat or k_dyna out of range")
        for value, allowed in ((self.on_done, ("stay", "vanish")), (self.actions, ("paper", "with_stay")),
                               (self.parked, ("static", "mobile")),
                               (self.rule, ("paper", "precedence"))):
            if value not in allowed:
                raise BadInput(f"{path}: {value!r} is not one of {', '.join(allowed)}")
        if self.on_done == "stay":
            goals = [a.goal for a in self.agents if a.goal is not None]
            if len(set(goals)) != len(goals):
                raise BadInput(f"{path}: two agents share a goal under on_done stay")

    def load_agents(self, s, path, here, map_path):
        if "agents" in s:
            agents = []
            for i, a in enumerate(field(s, "agents", path, "list")):
                where = f"{path}/agents/{i}"
                only_keys(a, {"name", "start", "goal", "coins", "sensing_range", "motion", "shielded"}, where)
                if ("goal" in a) == ("coins" in a):
                    raise BadInput(f"{where}: give exactly one of goal, coins")
                colour = field(a, "coins", where, "str")
                if colour is not None and colour not in COLOURS:
                    raise BadInput(f"{where}/coins: {colour!r} is not a colour")
                goal = (cell_of(self.grid, field(a, "goal", where, "list"), f"{where}/goal")
                        if "goal" in a else None)
                agents.append(Agent(check_name(field(a, "name", where, "str", required=True), where),
                                    cell_of(self.grid, field(a, "start", where, "list", required=True),
                                            f"{where}/start"),
                                    goal, colour, *self.common(a, where)))
            if not agents or any(not a.name for a in agents):
                raise BadInput(f"{path}/agents: no agents, or an empty name")
            return agents
        af = field(s, "agents_from", path, "obj")
        where = f"{path}/agents_from"
        only_keys(af, {"scen", "count", "sensing_range", "motion", "shielded"}, where)
        count = field(af, "count", where, "int", required=True)
        if count < 1:
            raise BadInput(f"{where}/count: must be at least 1")
        scen = find_file(field(af, "scen", where, "str", required=True), here, map_path)
        lines = [ln for ln in read_text(scen).replace("\r\n", "\n").split("\n") if ln.strip()]
        if lines and lines[0].split()[0] == "version":
            lines = lines[1:]
        if len(lines) < count:
            raise BadInput(f"{scen}: {len(lines)} agent lines, {count} asked for")
        common = self.common(af, where)
        agents = []
        for i, line in enumerate(lines[:count]):
            f = line.split("\t")
            try:
                w, h, sx, sy, gx, gy = (int(v) for v in f[2:8])
            except (ValueError, IndexError):
                raise BadInput(f"{scen}: line {i + 1}: not a .scen line") from None
            if (w, h) != (self.grid.width, self.grid.height):
                raise BadInput(f"{scen}: line {i + 1}: for a {w} x {h} map")
            agents.append(Agent(f"a{i}", cell_of(self.grid, [sx, sy], f"{scen}: line {i + 1} start"),
                                cell_of(self.grid, [gx, gy], f"{scen}: line {i + 1} goal"),
                                None, *common))
        return agents

    def check_reachable(self, path):
        """Semantics, "Choices": every goal and own coin is reachable on the static map."""
        motion = Motion(self.grid)
        for a in self.agents:
            seen, stack = {a.start}, [a.start]
            while stack:
                for _, t in motion.moves(a.motion, stack.pop()):
                    if t not in seen:
                        seen.add(t)
                        stack.append(t)
            wanted = [a.goal] if a.goal is not None else [c for c, col in self.coins if col == a.colour]
            if any(c not in seen for c in wanted):
                raise BadInput(f"{path}: agent {a.name!r} cannot reach its goal or a coin of its colour")

    @staticmethod
    def common(a, where):
        rho = field(a, "sensing_range", where, "int", 2)
        motion = field(a, "motion", where, "str", "4-connected")
        if not 0 <= rho <= 32768 or motion not in MODELS:
            raise BadInput(f"{where}: bad sensing_range or motion")
        return rho, motion, field(a, "shielded", where, "bool", True)

    def canonical_digest(self):
        """certificate.md `scenario.sha256`: SHA-256 of the canonical text (scenario.md,
        "Saving and the canonical form"): every field explicit, inline rows in ./@,
        rewards as floating-point numbers, sorted keys, no whitespace."""
        map_text, rows = self.grid.digest_text()
        xy = lambda c: list(self.grid.xy(c))
        agents = []
        for a in self.agents:
            d = {"name": a.name, "start": xy(a.start), "sensing_range": a.rho, "motion": a.motion,
                 "shielded": a.shielded}
            d.update({"goal": xy(a.goal)} if a.goal is not None else {"coins": a.colour})
            agents.append(d)
        canon = {"format": "pshield-scenario/1", "name": self.name, "map": {"rows": rows},
                 "agents": agents, "coins": [{"at": xy(c), "color": col} for c, col in self.coins],
                 "rewards": self.rewards,
                 "episode": {"max_steps": self.max_steps, "on_done": self.on_done, "actions": self.actions},
                 "shield": {"k_stat": self.k_stat, "k_dyna": self.k_dyna, "parked": self.parked,
                            "rule": self.rule}}
        text = json.dumps(canon, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
        sha = lambda t: hashlib.sha256(t.encode("utf-8")).hexdigest()
        return sha(text), sha(map_text)


# ---------------------------------------------------------------- the system

class System:
    """The composed shielded system of semantics "One step", "Observation", "The
    decentralized post-posed shield", "Parked neighbours", "The precedence rule".

    A state is (positions, coins, on_grid): a tuple of cells, a bitmask of present
    coins, a bitmask of agents on the grid ("Joint state, for counting")."""

    def __init__(self, scn, assumed="declared"):
        self.scn, self.grid, self.agents = scn, scn.grid, scn.agents
        self.motion = Motion(scn.grid)
        self.n = len(scn.agents)
        self.assumed = assumed
        self.all_coins = (1 << len(scn.coins)) - 1
        self.vanish = scn.on_done == "vanish"

    # -- tasks (semantics "Tasks and rewards")
    def done(self, i, pos, coins):
        a = self.agents[i]
        if a.goal is not None:
            return pos[i] == a.goal
        return not any(coins >> j & 1 for j, (_, col) in enumerate(self.scn.coins) if col == a.colour)

    def hazard(self, i, j):
        """Coin j is a hazard for agent i: another colour, or any coin for a goal agent."""
        return self.agents[i].colour != self.scn.coins[j][1]

    def active(self, s, i):
        pos, coins, on = s
        return on >> i & 1 and not self.done(i, pos, coins)

    def present_hazard_at(self, i, cell, coins):
        return any(c == cell and coins >> j & 1 and self.hazard(i, j) for j, (c, _) in enumerate(self.scn.coins))

    # -- observation and monitor
    def observe(self, s, i):
        """Semantics "Observation" and "Parked neighbours" item 1: the observed agents
        [(j, p_j, parked)] and the set of coin indices i believes present."""
        pos, coins, on = s
        me = self.agents[i]
        here = self.grid.xy(pos[i])
        seen = []
        for j in range(self.n):
            if j != i and on >> j & 1 and distance(me.motion, here, self.grid.xy(pos[j])) <= me.rho:
                parked = (self.scn.on_done == "stay" and self.scn.parked == "static"
                          and self.done(j, pos, coins))
                seen.append((j, pos[j], parked))
        believed = {j for j, (c, _) in enumerate(self.scn.coins)
                    if coins >> j & 1 or distance(me.motion, here, self.grid.xy(c)) > me.rho}
        return seen, believed

    def forbids(self, p_i, model_j, p_j, parked, t):
        """Does an observed neighbour at p_j, of declared model model_j, forbid target t?
        The paper rule (monitor item 2), parked neighbours (item 3 of "Parked
        neighbours"), the precedence rule (items 2, 3)."""
        if parked or t == p_j:
            return t == p_j
        model = model_j if self.assumed == "declared" else self.assumed
        if t not in self.motion.reach(model, p_j):
            return False
        if self.scn.rule == "paper":
            return True
        (tx, ty), (jx, jy), (ix, iy) = self.grid.xy(t), self.grid.xy(p_j), self.grid.xy(p_i)
        return RANK.get((tx - jx, ty - jy), 0) > RANK.get((tx - ix, ty - iy), 0)

    def monitor(self, s, i, obs, action):
        """varphi_i(o_i, a) of "The decentralized post-posed shield"."""
        if action == "stay":
            return True
        pos = s[0]
        t = self.motion.target(self.agents[i].motion, pos[i], action)
        if t is None:
            return False
        seen, believed = obs
        if any(self.scn.coins[j][0] == t and self.hazard(i, j) for j in believed):
            return False
        return not any(self.forbids(pos[i], self.agents[j].motion, p_j, parked, t) for j, p_j, parked in seen)

    def choices(self, s, i):
        """The actions agent i can take in s: only stay when inactive; every action of
        its model for an unshielded agent; the monitor's allowed ones otherwise
        ("Safety property": the successors are the product of these)."""
        if not self.active(s, i):
            return ["stay"]
        me = self.agents[i]
        if not me.shielded:
            return ["stay", *MODELS[me.motion]]
        obs = self.observe(s, i)
        return ["stay"] + [a for a, _ in self.motion.moves(me.motion, s[0][i]) if self.monitor(s, i, obs, a)]

    def shield(self, s, i, proposal):
        """phi_i(o_i(s), a): the proposal when the monitor allows it, stay otherwise."""
        if not self.active(s, i):
            return "stay"
        if not self.agents[i].shielded:
            return proposal
        return proposal if self.monitor(s, i, self.observe(s, i), proposal) else "stay"

    # -- the step and its violations
    def attempts(self, s, actions):
        """Step 2 of "One step": each agent's attempted cell (None for an impossible
        move) and the single-agent violations [(kind, (i,), cell)]."""
        pos, coins, on = s
        cells, bad = [], []
        for i, a in enumerate(actions):
            if not self.active(s, i):
                cells.append(pos[i])
                continue
            t = self.motion.target(self.agents[i].motion, pos[i], a)
            if t is None:  # certificate.md: the cell of a blocked_cell is the agent's own
                bad.append(("blocked_cell", (i,), self.grid.xy(pos[i])))
                cells.append(None)
            elif self.present_hazard_at(i, t, coins):
                bad.append(("hazard", (i,), self.grid.xy(t)))
                cells.append(None)
            else:
                cells.append(t)
        return cells, bad

    def violations(self, s, actions):
        """Every clause a transition breaks ("Safety property"): attempted impossible or
        hazardous moves, and pairs of agents on the grid attempting one cell or swapping."""
        pos, _, on = s
        cells, bad = self.attempts(s, actions)
        att = [pos[i] if c is None else c for i, c in enumerate(cells)]
        for i, j in itertools.combinations(range(self.n), 2):
            if on >> i & 1 and on >> j & 1:
                if att[i] == att[j]:
                    bad.append(("vertex_conflict", (i, j), self.grid.xy(att[i])))
                elif att[i] == pos[j] and att[j] == pos[i]:
                    bad.append(("swap", (i, j), self.grid.xy(pos[j])))
        return bad

    def step(self, s, actions):
        """The step function T with steps 2-4 of "One step". Conflicts are resolved
        in passes over the pairs (i, j), i < j, in order; a conflicting pair is sent
        back at once, so later pairs of the same pass see the new targets."""
        pos, coins, on = s
        cells, _ = self.attempts(s, actions)
        cur = [pos[i] if c is None else c for i, c in enumerate(cells)]
        grid_agents = [i for i in range(self.n) if on >> i & 1]
        changed = True
        while changed:
            changed = False
            for i, j in itertools.combinations(grid_agents, 2):
                if cur[i] == cur[j] or (cur[i] == pos[j] and cur[j] == pos[i] and cur[i] != pos[i]):
                    for k in (i, j):
                        changed |= cur[k] != pos[k]
                        cur[k] = pos[k]
        was_active = [self.active(s, i) for i in range(self.n)]
        return self.tasks(tuple(cur), coins, on, was_active)

    def tasks(self, pos, coins, on, was_active):
        """Step 4 of "One step": collect own coins; under vanish, done agents leave."""
        for i, a in enumerate(self.agents):
            if was_active[i] and a.colour is not None:
                for j, (c, col) in enumerate(self.scn.coins):
                    if c == pos[i] and col == a.colour:
                        coins &= ~(1 << j)
        if self.vanish:
            for i in range(self.n):
                if on >> i & 1 and self.done(i, pos, coins):
                    on &= ~(1 << i)
        return pos, coins, on

    def safe(self, s):
        """A safe joint state ("Safety property")."""
        pos, coins, on = s
        cells = [pos[i] for i in range(self.n) if on >> i & 1]
        return (len(set(cells)) == len(cells) and all(self.grid.free[c] for c in cells)
                and not any(on >> i & 1 and self.present_hazard_at(i, pos[i], coins) for i in range(self.n)))

    def initial(self, kind, limit):
        """W_0 of "Safety property": the given start, or every safe state with all coins
        present and no agent on a coin (under vanish, agents done there off the grid)."""
        full_grid = (1 << self.n) - 1
        if kind == "given":
            starts = tuple(a.start for a in self.agents)
            return [self.off_if_done(starts)]
        coin_cells = {c for c, _ in self.scn.coins}
        cells = [c for c, free in enumerate(self.grid.free) if free and c not in coin_cells]
        if len(cells) ** self.n > 4 * limit + 1000:
            raise Beyond(f"initial all: {len(cells)}^{self.n} placements, beyond the limit of {limit} states")
        out = []
        for pos in itertools.product(cells, repeat=self.n):
            s = self.off_if_done(pos) if self.vanish else (pos, self.all_coins, full_grid)
            if self.safe(s):
                out.append(s)
        return out

    def off_if_done(self, pos):
        on = (1 << self.n) - 1
        if self.vanish:
            for i in range(self.n):
                if self.done(i, pos, self.all_coins):
                    on &= ~(1 << i)
        return pos, self.all_coins, on


# ---------------------------------------------------------------- the search

def explore(system, initial, limit):
    """Breadth-first search of W_0 ⊆ W_1 ⊆ ... ("Safety property", "Joint state, for
    counting"). Returns (verdict, level_sizes, transitions, states).

    Violations involve one agent or a pair, and every combination of allowed actions
    is a joint action, so a state has a violating transition exactly when one agent's
    choices include an impossible or hazardous move, or two agents' attempted cells
    meet or swap. From a state without one the attempted cells are where the agents
    end, so its successors are the product of the agents' target sets, followed by
    the task step. A level d with a violating state is still expanded in full, except
    for its violating states, and then the search stops ("Joint state, for counting"):
    level_sizes ends at |W_d|, transitions sums over W_d, states counts W_d and the
    new states that level's other states reach."""
    simple = not system.scn.coins and not system.vanish  # then a state is known by its cells
    key = (lambda st: st[0]) if simple else (lambda st: st)
    seen = {key(st) for st in initial}
    sizes, transitions, frontier = [len(seen)], 0, list(initial)
    if not all(system.safe(st) for st in frontier):
        return "violated", sizes, 0, len(seen)
    while frontier:
        nxt, violated = [], False
        for st in frontier:
            acts = [system.choices(st, i) for i in range(system.n)]
            transitions += prod(len(a) for a in acts)
            if has_violation(system, st, acts):
                violated = True
                continue
            pos, coins, on = st
            targets = [[system.motion.target(system.agents[i].motion, pos[i], a) for a in acts[i]]
                       for i in range(system.n)]
            if simple:
                new = set(itertools.product(*targets)) - seen
                seen |= new
                nxt.extend((p, coins, on) for p in new)
            else:
                was_active = [system.active(st, i) for i in range(system.n)]
                for t in (system.tasks(p, coins, on, was_active) for p in itertools.product(*targets)):
                    if t not in seen:
                        seen.add(t)
                        nxt.append(t)
            if len(seen) > limit:
                raise Beyond(f"more than {limit} joint states (--max-states)")
        if violated:
            return "violated", sizes, transitions, len(seen)
        if nxt:
            sizes.append(len(seen))
        frontier = nxt
    return "certified", sizes, transitions, len(seen)


def has_violation(system, s, acts):
    """Does some joint action of the product `acts` break a clause in s?"""
    pos, coins, on = s
    cells = []
    for i, choice in enumerate(acts):
        ts = set()
        for a in choice:
            t = system.motion.target(system.agents[i].motion, pos[i], a)
            if t is None or (a != "stay" and system.present_hazard_at(i, t, coins)):
                return True
            ts.add(t)
        cells.append(ts)
    for i, j in itertools.combinations(range(system.n), 2):
        if on >> i & 1 and on >> j & 1:
            if cells[i] & cells[j] or (pos[j] in cells[i] and pos[i] in cells[j]):
                return True
    return False


def prod(values):
    out = 1
    for v in values:
        out *= v
    return out


# ---------------------------------------------------------------- the certificate

def check_claim(claim, expected, found):
    if isinstance(expected, list) and isinstance(found, list) and len(expected) == len(found):
        for k, (e, f) in enumerate(zip(expected, found)):
            check_claim(f"{claim}[{k}]", e, f)
    elif expected != found:
        raise Wrong(claim, json.dumps(expected), json.dumps(found))


def state_of(system, step, where):
    """A counterexample step as a state (certificate.md, `counterexample`)."""
    grid, n = system.grid, system.n
    pos = field(step, "positions", where, "list", required=True)
    if len(pos) != n:
        raise Wrong(f"{where}/positions", f"{len(pos)} agents", f"{n}")
    cells = []
    for i, xy in enumerate(pos):
        if (not isinstance(xy, list) or len(xy) != 2 or not all(isinstance(v, int) for v in xy)
                or not (0 <= xy[0] < grid.width and 0 <= xy[1] < grid.height)):
            raise Wrong(f"{where}/positions/{i}", json.dumps(xy), "a cell on the map")
        cells.append(xy[1] * grid.width + xy[0])

    def bits(key, count, default):
        if key not in step:
            return default
        values = field(step, key, where, "list")
        if len(values) != count or any(b not in (0, 1) for b in values):
            raise Wrong(f"{where}/{key}", json.dumps(values), f"{count} bits")
        return sum(b << j for j, b in enumerate(values))

    return tuple(cells), bits("coins_present", len(system.scn.coins), system.all_coins), bits("on_grid", n, (1 << n) - 1)


def check_counterexample(system, cert, initial, depth):
    """certificate.md, "What check-cert checks" item 4: the trace starts in W_0, every
    action is phi_i of the proposal, every step is T, the last transition breaks the
    clause named (for the agents and the cell named), no earlier one breaks any, and
    it is shortest: its violating step is the depth at which the search stops."""
    cx = field(cert, "counterexample", "certificate", "obj")
    if cx is None:
        raise Wrong("counterexample", "none", "a violation, so a counterexample is required")
    steps = field(cx, "steps", "counterexample", "list", required=True)
    if len(steps) < 2:
        raise Wrong("counterexample/steps", f"{len(steps)} steps", "at least 2")
    names = [a.name for a in system.agents]
    states = [state_of(system, st, f"counterexample/steps/{k}") for k, st in enumerate(steps)]
    if states[0] not in set(initial):
        raise Wrong("counterexample/steps/0", "a state of W_0", "a state outside W_0")
    for k in range(len(steps) - 1):
        where = f"counterexample/steps/{k}"
        s, props = states[k], field(steps[k], "proposals", where, "list", required=True)
        acts = field(steps[k], "actions", where, "list", required=True)
        if len(props) != system.n or len(acts) != system.n:
            raise Wrong(f"{where}/actions", f"{len(acts)} actions", f"{system.n}")
        for i in range(system.n):
            legal = ["stay", *MODELS[system.agents[i].motion]] if system.active(s, i) else ["stay"]
            if props[i] not in legal:
                raise Wrong(f"{where}/proposals/{i}", json.dumps(props[i]), f"one of {legal}")
            check_claim(f"{where}/actions/{i} (phi of {props[i]!r})", acts[i], system.shield(s, i, props[i]))
        check_claim(f"counterexample/steps/{k + 1} (the step from {k})", encode(system, states[k + 1]),
                    encode(system, system.step(s, acts)))
        broken = system.violations(s, acts)
        if k < len(steps) - 2 and broken:
            raise Wrong(f"{where}", "a legal step", f"already a {broken[0][0]}")
    v = field(cx, "violation", "counterexample", "obj", required=True)
    check_claim("counterexample/violation/step", v.get("step"), len(steps) - 2)
    check_claim("counterexample/violation/step (shortest)", v.get("step"), depth)
    found = [(kind, sorted(names[i] for i in who), list(cell)) for kind, who, cell in broken]
    named = (v.get("kind"), sorted(v.get("agents", [])) if isinstance(v.get("agents"), list) else None,
             v.get("cell"))
    if named not in found:
        raise Wrong("counterexample/violation", json.dumps(named),
                    json.dumps(found) if found else "no violation in the last transition")


def encode(system, s):
    """A state as the certificate writes it (positions, coins_present, on_grid)."""
    pos, coins, on = s
    out = {"positions": [list(system.grid.xy(c)) for c in pos]}
    if system.scn.coins:
        out["coins_present"] = [coins >> j & 1 for j in range(len(system.scn.coins))]
    if system.vanish:
        out["on_grid"] = [on >> i & 1 for i in range(system.n)]
    return out


def check_compositional(system, cert):
    """Re-derive a compositional certificate (docs/verification.md, "Compositional
    method"): the kinds (motion model, sensing range); per pair of kinds that two
    agents form, every ordered pair of free cells within Chebyshev distance 2, both
    mobile (each seeing only the other, believing no coin present) and, when finished
    agents park, with each one parked; per single-agent representative (kind and task
    colour), every free cell under every presence of the coins at step distance 1
    (walls and the corner rule do not matter for "next to it"). A pair
    that fails is checked by its witness (its count depends on the search order). The
    verdict is certified exactly when every agent is shielded and everything holds;
    with an unshielded agent nothing is computed."""
    scn, grid, motion = system.scn, system.grid, system.motion
    comp = field(cert, "compositional", "certificate", "obj", required=True)
    shielded = all(a.shielded for a in scn.agents)
    kinds = []
    for a in scn.agents if shielded else []:
        same = [k for k in kinds if (k["motion"], k["sensing_range"]) == (a.motion, a.rho)]
        if not same:
            kinds.append({"motion": a.motion, "sensing_range": a.rho, "agents": []})
        (same or kinds[-1:])[0]["agents"].append(a.name)
    check_claim("compositional.kinds", comp.get("kinds"), kinds)
    parking = scn.on_done == "stay" and scn.parked == "static"
    free = [c for c, f in enumerate(grid.free) if f]

    def targets(kind, p, other, q, other_parked):
        """{action: target} allowed to an agent of `kind` at p beside one of `other` at q."""
        model, rho = kind["motion"], kind["sensing_range"]
        sees = distance(model, grid.xy(p), grid.xy(q)) <= rho
        allowed = {a: t for a, t in motion.moves(model, p)
                   if not (sees and system.forbids(p, other["motion"], q, other_parked, t))}
        return {"stay": p, **allowed}

    def clash(ka, p, kb, q, parked):
        """The joint actions of the configuration that meet or swap."""
        ta = {"stay": p} if parked[0] else targets(ka, p, kb, q, parked[1])
        tb = {"stay": q} if parked[1] else targets(kb, q, ka, p, parked[0])
        return [(x, y, "vertex_conflict" if t == u else "swap") for x, t in ta.items() for y, u in tb.items()
                if t == u or (t == q and u == p)]

    found_pairs = field(comp, "pairs", "compositional", "list", required=True)
    pairs = [(a, b) for a, b in itertools.combinations_with_replacement(range(len(kinds)), 2)
             if a != b or len(kinds[a]["agents"]) > 1]
    check_claim("compositional.pairs (kinds)", [pr.get("kinds") for pr in found_pairs], [list(ab) for ab in pairs])
    configurations, holds_all = 0, shielded
    for k, ((a, b), claim) in enumerate(zip(pairs, found_pairs)):
        ka, kb = kinds[a], kinds[b]
        count, holds = 0, True
        for p in free:
            px, py = grid.xy(p)
            for dx, dy in itertools.product(range(-2, 3), repeat=2):
                if (dx or dy) and grid.is_free(px + dx, py + dy):
                    q = (py + dy) * grid.width + px + dx
                    count += 1
                    modes = [(False, False)] + ([(True, False), (False, True)] if parking else [])
                    holds = holds and not any(clash(ka, p, kb, q, m) for m in modes)
        mine = {"kinds": [a, b], "configurations": count * (3 if parking else 1),
                "parked_configurations": 2 * count if parking else 0, "result": "holds" if holds else "fails"}
        if holds or claim.get("result") != "fails":
            check_claim(f"compositional.pairs[{k}]", {x: claim.get(x) for x in mine}, mine)
        else:  # the witness must be a configuration of these kinds that meets or swaps
            w = field(claim, "witness", f"compositional.pairs[{k}]", "obj", required=True)
            try:
                (p, q), parked = (cell_of(grid, c, "witness") for c in w["cells"]), tuple(w["parked"])
                ok = (max(abs(u - v) for u, v in zip(grid.xy(p), grid.xy(q))) <= 2 and p != q
                      and (tuple(w["actions"]) + (w["kind"],)) in clash(ka, p, kb, q, parked))
            except (BadInput, KeyError, TypeError, ValueError):
                ok = False
            if not ok:
                raise Wrong(f"compositional.pairs[{k}].witness", json.dumps(w), "no conflict there")
        configurations += claim.get("configurations", 0) if not holds else mine["configurations"]
        holds_all &= holds

    reps = {}
    for i, a in enumerate(scn.agents if shielded else []):
        reps.setdefault((a.motion, a.rho, a.colour), i)
    singles = []
    for i in reps.values():
        me, count, holds = scn.agents[i], 0, True
        for p in free:
            near = [j for j, (c, _) in enumerate(scn.coins) if distance(me.motion, grid.xy(p), grid.xy(c)) == 1]
            for present in itertools.product((0, 1), repeat=len(near)):
                coins = sum(bit << j for bit, j in zip(present, near))
                st = (tuple(p if k == i else 0 for k in range(system.n)), coins, 1 << i)
                obs, count = system.observe(st, i), count + 1
                holds &= not any(system.present_hazard_at(i, t, coins) for a, t in motion.moves(me.motion, p)
                                 if system.monitor(st, i, obs, a))
        singles.append({"agent": me.name, "configurations": count, "result": "holds" if holds else "fails"})
        configurations += count
        holds_all &= holds
    found = [{k: v for k, v in sg.items() if k != "witness"} for sg in field(comp, "singles", "compositional", "list")]
    check_claim("compositional.singles", found, singles)
    verdict = "certified" if holds_all else "inconclusive"
    check_claim("compositional.verdict", comp.get("verdict"), verdict)
    check_claim("verdict", cert.get("verdict"), verdict)
    check_claim("stats.configurations", cert["stats"].get("configurations"), configurations)
    return f"compositional {verdict}, {len(pairs)} pairs of kinds, {len(singles)} single-agent checks"


def check(cert_path, scn_path, limit, parked, rule, map_path):
    cert = read_json(cert_path)
    scn = Scenario(scn_path, map_path, parked, rule)
    if not isinstance(cert, dict) or cert.get("format") != "pshield-certificate/1":
        raise BadInput(f"{cert_path}: not a pshield-certificate/1")
    for key in ("semantics", "scenario", "stats"):
        field(cert, key, cert_path, "obj", required=True)
    sem = cert["semantics"]
    if sem.get("id") != "pshield/1":
        raise BadInput(f"{cert_path}/semantics/id: not pshield/1")
    opts = field(sem, "options", f"{cert_path}/semantics", "obj", required=True)
    if opts.get("diagonal_corner_cutting") is not False or opts.get("attempted_unsafe_moves_are_violations") is not True:
        raise BadInput(f"{cert_path}/semantics/options: not the fixed rules of pshield/1")
    mine = {"on_done": scn.on_done, "parked": scn.parked, "rule": scn.rule, "assumed_neighbour_model": "declared"}
    for key, value in mine.items():
        if opts.get(key) != value:
            raise Stale(f"{cert_path}: certificate for other options: semantics.options.{key} is "
                           f"{json.dumps(opts.get(key))}, the scenario gives {json.dumps(value)}")
    sha, map_sha = scn.canonical_digest()
    c = cert["scenario"]
    for key, value in (("name", scn.name), ("map_sha256", map_sha), ("sha256", sha),
                       ("agents", len(scn.agents)), ("coins", len(scn.coins))):
        if c.get(key) != value:
            raise Stale(f"{cert_path}: certificate for another scenario: scenario.{key} is "
                           f"{json.dumps(c.get(key))}, the scenario gives {json.dumps(value)}")
    if cert.get("method") == "compositional":
        return check_compositional(System(scn), cert)
    if cert.get("method") != "exhaustive":
        raise BadInput(f"{cert_path}/method: {json.dumps(cert.get('method'))} is not a method")
    if cert.get("initial") not in ("given", "all"):
        raise BadInput(f"{cert_path}/initial: must be given or all")
    system = System(scn)
    w0 = system.initial(cert["initial"], limit)
    if len(w0) > limit:
        raise Beyond(f"|W_0| = {len(w0)}, more than {limit} joint states (--max-states)")
    verdict, sizes, transitions, states = explore(system, w0, limit)
    st = cert["stats"]
    for key in ("states", "transitions", "index_space", "depth"):
        field(st, key, f"{cert_path}/stats", "int", required=True)
    if not all(isinstance(v, int) for v in field(st, "level_sizes", f"{cert_path}/stats", "list", required=True)):
        raise BadInput(f"{cert_path}/stats/level_sizes: expected a list of integers")
    free = sum(system.grid.free)
    index_space = free ** system.n * 2 ** len(scn.coins) * (2 ** system.n if system.vanish else 1)
    check_claim("verdict", cert.get("verdict"), verdict)
    check_claim("stats.states", st.get("states"), states)
    check_claim("stats.depth", st.get("depth"), len(sizes) - 1)
    check_claim("stats.level_sizes", st.get("level_sizes"), sizes)
    check_claim("stats.transitions", st.get("transitions"), transitions)
    check_claim("stats.index_space", st.get("index_space"), index_space)
    if verdict == "violated":
        check_counterexample(system, cert, w0, len(sizes) - 1)
    elif "counterexample" in cert:
        raise Wrong("counterexample", "present", "none for a certified verdict")
    return f"{verdict}, {sizes[-1]} states, {transitions} transitions, depth {len(sizes) - 1}"


def main(argv):
    args, opts = [], {"--max-states": "1000000", "--parked": None, "--rule": None}
    map_path, it = [], iter(argv)
    for a in it:
        if a in ("-h", "--help"):
            print(__doc__)
            return 0
        if a in opts or a == "--map-path":
            value = next(it, None)
            if value is None:
                print(f"pshield-check: {a} needs a value", file=sys.stderr)
                return 2
            map_path.append(value) if a == "--map-path" else opts.__setitem__(a, value)
        elif a.startswith("-"):
            print(f"pshield-check: unknown option {a}", file=sys.stderr)
            return 2
        else:
            args.append(a)
    if len(args) != 2 or not opts["--max-states"].isdigit():
        print("usage: pshield-check.py CERT SCENARIO [--max-states N] [--parked static|mobile] "
              "[--rule paper|precedence] [--map-path DIR]...", file=sys.stderr)
        return 2
    start = time.monotonic()
    try:
        summary = check(args[0], args[1], int(opts["--max-states"]), opts["--parked"], opts["--rule"], map_path)
    except BadInput as e:
        print(f"{e.id}: {e}", file=sys.stderr)
        return 2
    except Wrong as e:
        print(f"pshield-check: {e}")
        return 1
    except Beyond as e:
        print(f"pshield-check: not re-checked: {e}")
        return 3
    print(f"pshield-check: ok: {summary} ({time.monotonic() - start:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
