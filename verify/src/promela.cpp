#include "pshield/verify/promela.hpp"

#include <algorithm>
#include <string_view>
#include <variant>
#include <vector>

#include "pshield/verify/certificate.hpp"
#include "pshield_verify_version.hpp"

namespace pshield {

namespace {

// The part of every model that does not depend on the scenario.
constexpr std::string_view kPrelude =
    R"(/* ---- semantics.md "Agents and actions": the actions, numbered as pshield::Action; stay is the
 * backup action. DX, DY: the move vector of an action (models/src/motion.cpp). ---- */
#define STAY 0
#define UP 1
#define DOWN 2
#define LEFT 3
#define RIGHT 4
#define UP_LEFT 5
#define UP_RIGHT 6
#define DOWN_LEFT 7
#define DOWN_RIGHT 8
#define DX(a) (((a) == LEFT || (a) == UP_LEFT || (a) == DOWN_LEFT) -> -1 : \
               (((a) == RIGHT || (a) == UP_RIGHT || (a) == DOWN_RIGHT) -> 1 : 0))
#define DY(a) (((a) == UP || (a) == UP_LEFT || (a) == UP_RIGHT) -> -1 : \
               (((a) == DOWN || (a) == DOWN_LEFT || (a) == DOWN_RIGHT) -> 1 : 0))

/* ---- Step metrics (semantics.md "Agents and actions": Manhattan for 4-connected, Chebyshev for
 * 8-connected), used for sensing. ---- */
#define ABS(v) (((v) < 0) -> -(v) : (v))
#define D4(ax, ay, bx, by) (ABS((ax) - (bx)) + ABS((ay) - (by)))
#define D8(ax, ay, bx, by) ((ABS((ax) - (bx)) > ABS((ay) - (by))) -> ABS((ax) - (bx)) : ABS((ay) - (by)))
/* T_i(p, a) is defined (MotionModel::step, docs/semantics.md corner rule) iff the target is on the map and
 * free and, for a diagonal move, both orthogonal cells it passes are free. */
#define LEGAL(px, py, dx, dy) (FREE_XY((px) + (dx), (py) + (dy)) && \
                               ((dx) == 0 || (dy) == 0 || (FREE_XY((px) + (dx), (py)) && FREE_XY((px), (py) + (dy)))))
/* semantics.md "Agents and actions": R_j(1 | p), the one-step reach, the cells j can occupy after one
 * step: p itself and every target of a legal move (a vector at distance 1 in the model's own metric). */
#define REACH4(px, py, qx, qy) (((qx) == (px) && (qy) == (py)) || \
                                (D4(px, py, qx, qy) == 1 && LEGAL(px, py, (qx) - (px), (qy) - (py))))
#define REACH8(px, py, qx, qy) (((qx) == (px) && (qy) == (py)) || \
                                (D8(px, py, qx, qy) == 1 && LEGAL(px, py, (qx) - (px), (qy) - (py))))

)";

constexpr std::string_view kActionNames[] = {"STAY",    "UP",       "DOWN",      "LEFT",      "RIGHT",
                                             "UP_LEFT", "UP_RIGHT", "DOWN_LEFT", "DOWN_RIGHT"};

// Text that can go inside a Promela /* */ comment.
std::string comment_text(std::string_view s) {
  std::string out;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const char c = s[k];
    if (c == '\n' || c == '\r') {
      out += ' ';
    } else if ((c == '*' && k + 1 < s.size() && s[k + 1] == '/') || (c == '/' && k + 1 < s.size() && s[k + 1] == '*')) {
      out += c;
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string str(std::int64_t v) {
  return std::to_string(v);
}

// Writes the model section by section; per-agent code is unrolled with the agent's parameters baked in.
class PromelaWriter {
 public:
  PromelaWriter(const Shield& shield, Initial initial)
      : shield_(shield), sc_(shield.scenario()), g_(sc_.grid()), initial_(initial), n_(sc_.agents().size()) {
    vanish_ = sc_.episode().on_done == OnDone::vanish;
  }

  std::string run() {
    header();
    grid_section();
    action_section();
    state_section();
    agent_section();
    init_process();
    return out_;
  }

 private:
  // ---- output helpers ----
  void line(int indent, std::string_view text) {
    out_.append(static_cast<std::size_t>(indent) * 2, ' ');
    out_ += text;
    out_ += '\n';
  }
  void blank() { out_ += '\n'; }
  // A declaration with its comment in a column of its own.
  void decl(std::string text, std::string_view comment) {
    if (!comment.empty()) {
      text.resize(std::max<std::size_t>(text.size() + 1, 26), ' ');
      text += "/* " + std::string(comment) + " */";
    }
    line(0, text);
  }

  [[nodiscard]] std::string agent_label(std::size_t i) const {
    return "agent " + str(static_cast<std::int64_t>(i)) + " \"" + comment_text(sc_.agents()[i].name) + "\"";
  }
  [[nodiscard]] std::string cell_text(Cell c) const { return to_string(g_.coord(c)); }
  [[nodiscard]] static std::string idx(std::string_view array, std::size_t i) {
    return std::string(array) + "[" + std::to_string(i) + "]";
  }

  // The step metric of a motion model (semantics.md "Agents and actions").
  [[nodiscard]] static std::string metric(MotionModel m) {
    return m.kind() == MotionModel::Kind::eight_connected ? "D8" : "D4";
  }
  [[nodiscard]] static std::string reach(MotionModel m) {
    return m.kind() == MotionModel::Kind::eight_connected ? "REACH8" : "REACH4";
  }
  // The model agent i assumes for neighbour j (ShieldOptions).
  [[nodiscard]] MotionModel assumed_model(std::size_t j) const {
    return shield_.options().assumed_neighbour_model.value_or(sc_.agents()[j].motion);
  }

  [[nodiscard]] bool precedence() const { return sc_.shield().rule == Rule::precedence; }

  [[nodiscard]] std::vector<std::size_t> hazard_coins(std::size_t i) const {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < sc_.coins().size(); ++k) {
      if (coin_is_hazard_for(sc_, i, k)) out.push_back(k);
    }
    return out;
  }
  [[nodiscard]] std::vector<std::size_t> own_coins(std::size_t i) const {
    std::vector<std::size_t> out;
    if (const auto* t = std::get_if<CoinTask>(&sc_.agents()[i].task)) {
      for (std::size_t k = 0; k < sc_.coins().size(); ++k) {
        if (sc_.coins()[k].colour == t->colour) out.push_back(k);
      }
    }
    return out;
  }

  // "tx[i] == cx && ty[i] == cy": agent i's target is the cell of coin k.
  [[nodiscard]] std::string target_is(std::size_t i, std::size_t k) const {
    const Coord c = g_.coord(sc_.coins()[k].cell);
    return idx("tx", i) + " == " + str(c.x) + " && " + idx("ty", i) + " == " + str(c.y);
  }

  [[nodiscard]] std::string task_text(std::size_t i) const {
    const AgentSpec& a = sc_.agents()[i];
    if (const auto* goal = std::get_if<GoalTask>(&a.task)) return "goal " + cell_text(goal->goal);
    return "coins of colour " + comment_text(std::get<CoinTask>(a.task).colour);
  }

  // ---- sections ----
  void header() {
    line(0, "/*");
    line(0,
         " * The shielded joint system of scenario \"" + comment_text(sc_.name()) + "\" as a Promela model for SPIN,");
    line(0, " * written by pshield " PSHIELD_VERIFY_VERSION " (pshield export --format promela). Semantics pshield/1:");
    line(0, " * docs/semantics.md (in the pshield repository); clauses are quoted by their headings below.");
    line(0, " * scenario sha256 " + scenario_digest(sc_));
    line(0, std::string(" * on_done \"") + std::string(to_string(sc_.episode().on_done)) + "\", parked \"" +
                std::string(to_string(sc_.shield().parked)) + "\"" +
                (sc_.parks_done_agents() ? ": a done agent is a parked neighbour, it forbids only its own cell."
                                         : ": every observed agent forbids its whole one-step reach."));
    if (precedence()) {
      line(0,
           " * rule \"precedence\" (docs/semantics.md \"The precedence rule\"): an observed agent at work forbids its");
      line(0, " * own cell, and a cell of its one-step reach only when its move into it has the higher RANK.");
    } else {
      line(0, " * rule \"paper\": an observed agent at work forbids its whole one-step reach.");
    }
    line(0, " *");
    if (initial_ == Initial::given) {
      line(0, " * W_0: the scenario's start configuration (initial \"given\").");
    } else {
      line(0, " * W_0: every safe joint state with all coins present and no agent on a coin cell (initial \"all\").");
    }
    line(0,
         " * Property (semantics.md \"Safety property\"), asserted on every joint transition: no attempted move of an");
    line(0,
         " * active agent into a blocked or off-map cell or onto a present hazard of its own, no vertex conflict, no");
    line(0, " * swap. This is what `pshield certify --method exhaustive` checks.");
    line(0, " *");
    line(0, " * Check:  spin -a model.pml && gcc -O2 -DSAFETY -o pan pan.c && ./pan -m1000000");
    line(0, " *   \"errors: 0\": certified (raise -m if pan reports \"max search depth too small\");");
    line(0, " *   \"errors: 1\": violated; `spin -t -p model.pml` replays the trail.");
    line(0,
         " * pan's \"states, stored\" is |W_0 u W_1 u ...| plus init's own states outside the main loop: its initial");
    line(0,
         " * state, and for initial \"all\" the one dead end of the discarded choices of positions (when some choice");
    line(0, " * is discarded, as with two agents or more). Between steps the state vector is the joint state.");
    line(0, " */");
    blank();
  }

  void grid_section() {
    line(0, "/* ---- semantics.md \"Grid and coordinates\": W x H cells, [x, y] with [0, 0] the top-left cell, cell");
    line(0, " * index y * W + x. Off-map is blocked. ---- */");
    line(0, "#define W " + str(g_.width()));
    line(0, "#define H " + str(g_.height()));
    line(0, "#define NCELLS " + str(static_cast<std::int64_t>(g_.cell_count())));
    line(0, "#define X(c) ((c) % W)");
    line(0, "#define Y(c) ((c) / W)");
    line(0,
         "/* The map, a constant table: FREE[c] == 1 iff cell c is free. Set once at the start of init; hidden: not");
    line(0, " * part of the state vector. */");
    line(0, "hidden byte FREE[NCELLS];");
    line(0, "#define FREE_XY(x, y) ((x) >= 0 && (x) < W && (y) >= 0 && (y) < H && FREE[(y) * W + (x)])");
    blank();
  }

  // The actions, metrics, legal moves and one-step reach: the same for every scenario.
  void action_section() {
    out_ += kPrelude;
    if (precedence()) {
      // pshield::direction_rank (synth/shield.hpp).
      out_ +=
          "/* ---- docs/semantics.md \"The precedence rule\": the direction rank, E > S > W > N > SE > SW > NW > NE;\n"
          " * 0 for stay (pshield::direction_rank). ---- */\n"
          "#define RANK(dx, dy) (((dx) == 1 && (dy) == 0) -> 8 : (((dx) == 0 && (dy) == 1) -> 7 : \\\n"
          "                     (((dx) == -1 && (dy) == 0) -> 6 : (((dx) == 0 && (dy) == -1) -> 5 : \\\n"
          "                     (((dx) == 1 && (dy) == 1) -> 4 : (((dx) == -1 && (dy) == 1) -> 3 : \\\n"
          "                     (((dx) == -1 && (dy) == -1) -> 2 : (((dx) == 1 && (dy) == -1) -> 1 : 0))))))))\n\n";
    }
  }

  void state_section() {
    const std::string N = str(static_cast<std::int64_t>(n_));
    const std::size_t cells = g_.cell_count();
    const std::string pos_type = cells <= 256 ? "byte" : cells <= 32768 ? "short" : "int";
    line(0,
         "/* ---- semantics.md \"Joint state, for counting\": the agents' positions, the presence bit of every coin");
    line(0, " * and, under on_done \"vanish\", each agent's on-grid bit. ---- */");
    line(0, pos_type + " pos[" + N + "];  /* cell index of each agent */");
    if (!sc_.coins().empty()) {
      line(0, "bit coin[" + str(static_cast<std::int64_t>(sc_.coins().size())) +
                  "] = 1;  /* 1 while not collected; every coin is there at the start */");
      for (std::size_t k = 0; k < sc_.coins().size(); ++k) {
        line(0, "/*   coin " + std::to_string(k) + ": " + comment_text(sc_.coins()[k].colour) + " at " +
                    cell_text(sc_.coins()[k].cell) + " (cell " + std::to_string(sc_.coins()[k].cell) + ") */");
      }
    }
    if (vanish_) {
      line(0, "bit ongrid[" + N + "] = 1;  /* on_done \"vanish\": 0 once the agent is done and has left the grid */");
    } else {
      line(0, "/* on_done \"stay\": every agent stays on the grid, so there are no on-grid bits. */");
    }
    line(0,
         "/* The proposals of the step in progress; reset to STAY when a step ends, so that between steps the state");
    line(0, " * vector is the joint state alone. */");
    line(0, "byte prop[" + N + "];");
    blank();
    line(0, "/* Scratch of one step, only used inside its d_step (hidden: not part of the state vector). */");
    decl("hidden byte act[" + N + "];", "phi_i(o_i(s), prop[i]), the shielded action");
    decl("hidden byte isactive[" + N + "];", "on the grid and not done in s: it moves (models/world.cpp step())");
    decl("hidden int px[" + N + "];", "coordinates in s");
    decl("hidden int py[" + N + "];", "");
    decl("hidden int tx[" + N + "];", "coordinates of the attempted target");
    decl("hidden int ty[" + N + "];", "");
    decl("hidden byte safe;", "varphi_i(o_i, a) as it is being computed");
    decl("hidden int k;", "loop counter of the map table");
    blank();
  }

  void agent_section() {
    line(0, "/* ---- The agents (semantics.md \"Agents and actions\", \"Tasks and rewards\"). DONE: agent_done(), the");
    line(0, " * task is finished; ACTIVE: on the grid and not done, so it moves (a done agent only stays). ---- */");
    for (std::size_t i = 0; i < n_; ++i) {
      const AgentSpec& a = sc_.agents()[i];
      line(0, "/* " + agent_label(i) + ": " + std::string(a.motion.name()) + ", sensing range " + str(a.sensing_range) +
                  ", " + task_text(i) + ", " + (a.shielded ? "shielded" : "unshielded") + ", start " +
                  cell_text(a.start) + " */");
      std::string done;
      if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
        done = "(" + idx("pos", i) + " == " + std::to_string(goal->goal) + ")";
      } else {
        const auto own = own_coins(i);
        std::string any;
        for (std::size_t k : own) any += (any.empty() ? "" : " || ") + idx("coin", k);
        done = any.empty() ? "1" : "(!(" + any + "))";
      }
      line(0, "#define DONE" + std::to_string(i) + " " + done);
      line(0, "#define ACTIVE" + std::to_string(i) + " (" + (vanish_ ? idx("ongrid", i) + " && " : std::string()) +
                  "!DONE" + std::to_string(i) + ")");
    }
    blank();
    // The safe-state predicate (check_state()).
    line(0,
         "/* semantics.md \"Safety property\", safe state (check_state()): no on-grid agent on a blocked cell or on a");
    line(0, " * present hazard of its own, no two on-grid agents in one cell. */");
    std::vector<std::string> terms;
    for (std::size_t i = 0; i < n_; ++i) {
      std::string t = "FREE[" + idx("pos", i) + "]";
      for (std::size_t k : hazard_coins(i)) {
        t += " && !(" + idx("pos", i) + " == " + std::to_string(sc_.coins()[k].cell) + " && " + idx("coin", k) + ")";
      }
      terms.push_back(vanish_ ? "(!" + idx("ongrid", i) + " || (" + t + "))" : "(" + t + ")");
    }
    for (std::size_t i = 0; i < n_; ++i) {
      for (std::size_t j = i + 1; j < n_; ++j) {
        std::string t = idx("pos", i) + " != " + idx("pos", j);
        if (vanish_) t = "!" + idx("ongrid", i) + " || !" + idx("ongrid", j) + " || " + t;
        terms.push_back("(" + t + ")");
      }
    }
    line(0, "#define SAFE_STATE ( \\");
    for (std::size_t t = 0; t < terms.size(); ++t) {
      line(1, terms[t] + (t + 1 < terms.size() ? " && \\" : " \\"));
    }
    line(0, ")");
    blank();
  }

  void map_table(int ind) {
    line(ind, "/* The map table (semantics.md \"Grid and coordinates\"): the free cells, row by row. */");
    const auto rows = g_.to_rows();
    for (std::int64_t y = 0; y < g_.height(); ++y) {
      std::string stmts;
      for (std::int64_t x = 0; x < g_.width();) {
        if (!g_.is_free(Coord{x, y})) {
          ++x;
          continue;
        }
        std::int64_t end = x;
        while (end + 1 < g_.width() && g_.is_free(Coord{end + 1, y})) ++end;
        const std::int64_t a = y * g_.width() + x;
        const std::int64_t b = y * g_.width() + end;
        if (!stmts.empty()) stmts += " ";
        stmts += a == b ? "FREE[" + str(a) + "] = 1;" : "for (k : " + str(a) + " .. " + str(b) + ") { FREE[k] = 1 };";
        x = end + 1;
      }
      line(ind, "/* row " + str(y) + ": " + rows[static_cast<std::size_t>(y)] + " */");
      if (!stmts.empty()) line(ind, stmts);
    }
    line(ind, "k = 0;");
  }

  void initial_given(int ind) {
    line(ind, "/* W_0 = {the scenario's start} (initial \"given\"; models/world.cpp initial_state()). */");
    for (std::size_t i = 0; i < n_; ++i) {
      line(ind, idx("pos", i) + " = " + std::to_string(sc_.agents()[i].start) + ";  /* " + agent_label(i) + " at " +
                    cell_text(sc_.agents()[i].start) + " */");
    }
    if (vanish_) {
      line(ind, "/* on_done \"vanish\": an agent that is done at the start is off the grid */");
      for (std::size_t i = 0; i < n_; ++i) line(ind, idx("ongrid", i) + " = !DONE" + std::to_string(i) + ";");
    }
    line(ind, "/* The start state must itself be safe. */");
    line(ind, "assert(SAFE_STATE)");
  }

  void initial_all(int ind) {
    line(ind,
         "/* W_0 for initial \"all\" (semantics.md \"Safety property\", detail::Exhaustive::seed_all()): every agent "
         "on");
    line(ind, " * any free cell that holds no coin, all coins present; under \"vanish\" a done agent is off the grid;");
    line(ind, " * the states that are not safe are discarded. */");
    std::vector<Cell> cands;
    for (Cell c = 0; c < g_.cell_count(); ++c) {
      if (g_.is_free(c) && !sc_.coin_at(c)) cands.push_back(c);
    }
    for (std::size_t i = 0; i < n_; ++i) {
      line(ind, "/* " + agent_label(i) + " */");
      if (cands.empty()) {
        line(ind, "goto end_discarded;  /* no free cell without a coin: W_0 is empty */");
        continue;
      }
      line(ind, "if");
      for (Cell c : cands) {
        line(ind, ":: " + idx("pos", i) + " = " + std::to_string(c) + "  /* " + cell_text(c) + " */");
      }
      line(ind, "fi;");
    }
    if (vanish_) {
      for (std::size_t i = 0; i < n_; ++i) line(ind, idx("ongrid", i) + " = !DONE" + std::to_string(i) + ";");
    }
    line(ind, "if");
    line(ind, ":: SAFE_STATE -> skip");
    line(ind, ":: else ->");
    line(ind + 1,
         "/* Not a safe state, so not in W_0: go to one fixed dead end (the initial values), a valid end state. */");
    std::string reset;
    for (std::size_t i = 0; i < n_; ++i) reset += (reset.empty() ? "" : " ") + idx("pos", i) + " = 0;";
    if (vanish_) {
      for (std::size_t i = 0; i < n_; ++i) reset += " " + idx("ongrid", i) + " = 1;";
    }
    line(ind + 1, reset);
    line(ind + 1, "goto end_discarded");
    line(ind, "fi");
  }

  void proposals(int ind) {
    line(ind,
         "/* semantics.md \"One step\": all agents choose at once. A proposal is one of the agent's motion model's");
    line(ind,
         " * moves (the policy actions A_i) or stay, which the verifier quantifies over too; an agent that is done");
    line(ind, " * or off the grid only stays (proofs/THEOREM.md (H1)). Every proposer is covered: the property is");
    line(ind, " * policy-agnostic. */");
    for (std::size_t i = 0; i < n_; ++i) {
      const AgentSpec& a = sc_.agents()[i];
      line(ind, "/* " + agent_label(i) + " (" + std::string(a.motion.name()) + ") */");
      line(ind, "if");
      line(ind, ":: " + idx("prop", i) + " = STAY");
      for (Action m : a.motion.moves()) {
        line(ind, ":: ACTIVE" + std::to_string(i) + " -> " + idx("prop", i) + " = " +
                      std::string(kActionNames[static_cast<std::size_t>(m)]));
      }
      line(ind, "fi;");
    }
  }

  void shield_of(int ind, std::size_t i) {
    const AgentSpec& me = sc_.agents()[i];
    const std::string I = std::to_string(i);
    const std::string p = idx("prop", i);
    const std::string x = idx("px", i);
    const std::string y = idx("py", i);
    line(ind, "/* " + agent_label(i) + " (" + std::string(me.motion.name()) + ", sensing range " +
                  str(me.sensing_range) + "): act[" + I + "] = phi_" + I + "(o_" + I + "(s), prop[" + I + "]) */");
    if (!me.shielded) {
      line(ind, "/* unshielded: the proposal is executed as it is (the verifier treats every move as attempted) */");
      line(ind, idx("act", i) + " = " + p + ";");
      return;
    }
    line(ind,
         "/* semantics.md \"The decentralized post-posed shield\" 1.: a == stay is safe; phi_i falls back to stay */");
    line(ind, idx("act", i) + " = STAY;");
    line(ind, "if");
    line(ind, ":: " + p + " != STAY ->");
    const int in = ind + 1;
    line(in, idx("tx", i) + " = " + x + " + DX(" + p + ");");
    line(in, idx("ty", i) + " = " + y + " + DY(" + p + ");");
    line(in,
         "/* 2.: the target t = T_i(p_i, a) is a free, on-map cell (and a diagonal move cuts no blocked corner) */");
    line(in, "safe = LEGAL(" + x + ", " + y + ", DX(" + p + "), DY(" + p + "));");
    const auto haz = hazard_coins(i);
    if (haz.empty()) {
      line(in, "/* 2.: ... not a hazard for agent " + I + ": no coin is one */");
    } else {
      line(in, "/* 2.: ... not a hazard for agent " + I + " as o_" + I +
                   " tells it: a coin within sensing range is there iff its bit says so,");
      line(in, " * one out of range counts as still there (semantics.md \"Observation\") */");
      for (std::size_t k : haz) {
        const Coord c = g_.coord(sc_.coins()[k].cell);
        line(in, "safe = safe && !(" + target_is(i, k) + " && (" + idx("coin", k) + " || " + metric(me.motion) + "(" +
                     x + ", " + y + ", " + str(c.x) + ", " + str(c.y) + ") > " + str(me.sensing_range) +
                     "));  /* coin " + std::to_string(k) + " */");
      }
    }
    line(in,
         "/* 2.: ... and t is not in R_j(1 | p_j) of any observed agent j (semantics.md \"Observation\": j is on the");
    line(in, " * grid and within distance " + str(me.sensing_range) + " of p_" + I + " in agent " + I +
                 "'s own metric; R_j under the model agent " + I + " assumes for j) */");
    if (precedence()) {
      line(in, "/* docs/semantics.md \"The precedence rule\": a neighbour j at work forbids p_j, and a cell t of");
      line(in, " * R_j(1 | p_j) only when RANK(t - p_j) > RANK(t - p_i) (orthogonal before diagonal) */");
    }
    if (sc_.parks_done_agents()) {
      line(in, "/* docs/semantics.md \"Parked neighbours\" (parked \"static\"): a neighbour j that is done (DONEj)");
      line(in, " * is parked, it only stays, and forbids only its own cell p_j */");
    }
    for (std::size_t j = 0; j < n_; ++j) {
      if (j == i) continue;
      const MotionModel m = assumed_model(j);
      std::string observed = metric(me.motion) + "(" + x + ", " + y + ", " + idx("px", j) + ", " + idx("py", j) +
                             ") <= " + str(me.sensing_range);
      if (vanish_) observed = idx("ongrid", j) + " && " + observed;
      std::string forbidden =
          reach(m) + "(" + idx("px", j) + ", " + idx("py", j) + ", " + idx("tx", i) + ", " + idx("ty", i) + ")";
      if (precedence()) {
        // docs/semantics.md "The precedence rule": p_j, or t in R_j(1 | p_j)
        // entered by j with a higher rank than agent i's own move.
        forbidden = "((" + idx("tx", i) + " == " + idx("px", j) + " && " + idx("ty", i) + " == " + idx("py", j) +
                    ") || (" + forbidden + " && RANK(" + idx("tx", i) + " - " + idx("px", j) + ", " + idx("ty", i) +
                    " - " + idx("py", j) + ") > RANK(DX(" + p + "), DY(" + p + "))))";
      }
      if (sc_.parks_done_agents()) {
        forbidden = "(DONE" + std::to_string(j) + " -> (" + idx("tx", i) + " == " + idx("px", j) + " && " +
                    idx("ty", i) + " == " + idx("py", j) + ") : " + forbidden + ")";
      }
      line(in, "safe = safe && !(" + observed + " && " + forbidden + ");  /* " + agent_label(j) + ", " +
                   std::string(m.name()) + (sc_.parks_done_agents() ? ", parked once done" : "") + " */");
    }
    line(in, "if");
    line(in, ":: safe -> " + idx("act", i) + " = " + p);
    line(in, ":: else -> skip");
    line(in, "fi");
    line(ind, ":: else -> skip");
    line(ind, "fi;");
  }

  void step_body(int ind) {
    line(ind, "/* The state s: coordinates and who is active (models/world.cpp step(): on the grid and not done). */");
    for (std::size_t i = 0; i < n_; ++i) {
      line(ind, idx("px", i) + " = X(" + idx("pos", i) + "); " + idx("py", i) + " = Y(" + idx("pos", i) + "); " +
                    idx("isactive", i) + " = ACTIVE" + std::to_string(i) + ";");
    }
    line(ind, "/* The shields: each agent's proposal through its own phi_i, as Shield::is_safe decides it. */");
    for (std::size_t i = 0; i < n_; ++i) shield_of(ind, i);
    line(ind,
         "/* semantics.md \"One step\": T(s, a) = (T_1(s_1, a_1), ..., T_N(s_N, a_N)), the attempted targets of the");
    line(ind, " * shielded actions; a done or off-grid agent's action is stay. */");
    for (std::size_t i = 0; i < n_; ++i) {
      line(ind, idx("tx", i) + " = " + idx("px", i) + " + DX(" + idx("act", i) + "); " + idx("ty", i) + " = " +
                    idx("py", i) + " + DY(" + idx("act", i) + ");");
    }
    line(ind, "/* semantics.md \"Safety property\" on this transition (the exhaustive checker's find_violation()). */");
    for (std::size_t i = 0; i < n_; ++i) {
      const std::string on = vanish_ ? "!" + idx("ongrid", i) + " || " : std::string();
      line(ind, "/* " + agent_label(i) +
                    ": no attempted move into a blocked or off-map cell, nor onto a present "
                    "hazard */");
      line(ind, "assert(" + on + idx("act", i) + " == STAY || LEGAL(" + idx("px", i) + ", " + idx("py", i) + ", DX(" +
                    idx("act", i) + "), DY(" + idx("act", i) + ")));");
      for (std::size_t k : hazard_coins(i)) {
        line(ind, "assert(" + on + "!(" + target_is(i, k) + " && " + idx("coin", k) + "));  /* coin " +
                      std::to_string(k) + " */");
      }
    }
    for (std::size_t i = 0; i < n_; ++i) {
      for (std::size_t j = i + 1; j < n_; ++j) {
        const std::string both = vanish_ ? idx("ongrid", i) + " && " + idx("ongrid", j) + " && " : std::string();
        line(ind, "/* agents " + std::to_string(i) + " and " + std::to_string(j) +
                      ": no vertex conflict (one target cell), no swap (they exchange cells) */");
        line(ind, "assert(!(" + both + idx("tx", i) + " == " + idx("tx", j) + " && " + idx("ty", i) +
                      " == " + idx("ty", j) + "));");
        line(ind, "assert(!(" + both + idx("act", i) + " != STAY && " + idx("tx", i) + " == " + idx("px", j) + " && " +
                      idx("ty", i) + " == " + idx("py", j) + " && " + idx("tx", j) + " == " + idx("px", i) + " && " +
                      idx("ty", j) + " == " + idx("py", i) + "));");
      }
    }
    line(ind, "/* The successor, as models/world.cpp step() computes it. The shielded actions are applied");
    line(ind, " * synchronously; the assertions above leave nothing to step()'s blocking and conflict resolution. */");
    for (std::size_t i = 0; i < n_; ++i) {
      line(ind, idx("pos", i) + " = " + idx("ty", i) + " * W + " + idx("tx", i) + ";");
    }
    bool any_coins = false;
    for (std::size_t i = 0; i < n_; ++i) any_coins = any_coins || !own_coins(i).empty();
    if (any_coins) {
      line(
          ind,
          "/* semantics.md \"Tasks and rewards\": an active agent that steps onto a coin of its colour collects it */");
      for (std::size_t i = 0; i < n_; ++i) {
        for (std::size_t k : own_coins(i)) {
          line(ind, "if :: " + idx("isactive", i) + " && " + idx("pos", i) + " == " +
                        std::to_string(sc_.coins()[k].cell) + " && " + idx("coin", k) + " -> " + idx("coin", k) +
                        " = 0 :: else -> skip fi;  /* " + agent_label(i) + ", coin " + std::to_string(k) + " */");
        }
      }
    }
    if (vanish_) {
      line(ind, "/* semantics.md \"Tasks and rewards\", on_done \"vanish\": a done agent leaves the grid */");
      for (std::size_t i = 0; i < n_; ++i) {
        line(ind, "if :: " + idx("ongrid", i) + " && DONE" + std::to_string(i) + " -> " + idx("ongrid", i) +
                      " = 0 :: else -> skip fi;");
      }
    } else {
      line(ind, "/* semantics.md \"Tasks and rewards\", on_done \"stay\": a done agent stays, still an obstacle */");
    }
    line(ind, "/* The step is over: clear the proposals so that the state vector is the joint state. */");
    std::string reset;
    for (std::size_t i = 0; i < n_; ++i) reset += (i == 0 ? "" : " ") + idx("prop", i) + " = STAY;";
    reset.pop_back();
    line(ind, reset);
  }

  void init_process() {
    line(0, "init {");
    if (initial_ == Initial::given) {
      line(1, "d_step {");
      map_table(2);
      initial_given(2);
      line(1, "};");
    } else {
      line(1, "atomic {");
      line(2, "d_step {");
      map_table(3);
      line(2, "};");
      initial_all(2);
      line(1, "};");
    }
    blank();
    line(1,
         "/* W_t = union over s in W_{t-1} and every proposal of T(s, (phi_1(o_1(s), a_1), ..., phi_N(o_N(s), a_N)))");
    line(1, " * (semantics.md \"Safety property\"): one atomic step per joint transition. */");
    line(1, "do");
    line(1, ":: atomic {");
    proposals(3);
    line(3, "d_step {");
    step_body(4);
    line(3, "}");
    line(2, "}");
    line(1, "od;");
    if (initial_ == Initial::all) {
      blank();
      line(0, "end_discarded:  /* an \"end\" label: pan takes this dead end for a valid end state */");
      line(1, "false");
    }
    line(0, "}");
  }

  const Shield& shield_;
  const Scenario& sc_;
  const Grid& g_;
  Initial initial_;
  std::size_t n_;
  bool vanish_ = false;
  std::string out_;
};

}  // namespace

std::string export_promela(const Shield& shield, Initial initial) {
  return PromelaWriter(shield, initial).run();
}

}  // namespace pshield
