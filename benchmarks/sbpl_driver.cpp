// One cold SBPL query on the planner's lattice (issue 24): our own driver, calling SBPL 1.3.1's API.
//
//   sbpl_driver ENV.cfg LATTICE.mprim LATTICE.costs HALF_LENGTH HALF_WIDTH EPS EPS_STEP
//
// Reads the environment and the motion primitives (EnvironmentNAVXYTHETALAT::InitializeEnv), sets
// every action's cost from the costs file written by sbpl_lattice.py (the planner's times, in that
// file's unit), and runs ARA* forward from the environment's start to its goal, from ε = EPS down by
// EPS_STEP to ε = 1.  Its last line on stdout is one JSON object: found, cost (in the costs' unit),
// expansions (in all, and to the first solution), the seconds of the build (reading and
// precomputing the actions) and of the search (heuristic included: SBPL computes it on the first
// search), and VmHWM from /proc/self/status in kB.  Build with benchmarks/bench_planner_scale.py --sbpl DIR.

#include <sbpl/headers.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long vm_hwm_kb() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
        if (line.rfind("VmHWM:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
    }
    return -1;
}

// The environment with its action costs set from outside: SBPL keeps them in a protected table.
class CostedEnvironment : public EnvironmentNAVXYTHETALAT {
public:
    // Returns how many actions got a cost; every action must have one.
    int set_costs(const char* path) {
        std::map<std::tuple<int, int, int, int>, unsigned int> costs;
        std::ifstream in(path);
        int k, dx, dy, k1;
        unsigned int cost;
        while (in >> k >> dx >> dy >> k1 >> cost) costs[std::make_tuple(k, dx, dy, k1)] = cost;
        int set = 0;
        for (int t = 0; t < EnvNAVXYTHETALATCfg.NumThetaDirs; t++) {
            for (int a = 0; a < EnvNAVXYTHETALATCfg.actionwidth; a++) {
                EnvNAVXYTHETALATAction_t& action = EnvNAVXYTHETALATCfg.ActionsV[t][a];
                auto it = costs.find(std::make_tuple(int(action.starttheta), int(action.dX), int(action.dY),
                                                     int(action.endtheta)));
                if (it == costs.end()) return -1;
                action.cost = it->second;
                set++;
            }
        }
        return set;
    }
};

}  // namespace

int main(int argc, char** argv) {
    if (argc != 8) {
        std::fprintf(stderr, "usage: %s ENV.cfg LATTICE.mprim LATTICE.costs HALF_LENGTH HALF_WIDTH EPS EPS_STEP\n",
                     argv[0]);
        return 2;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double a = std::atof(argv[4]), b = std::atof(argv[5]);
    std::vector<sbpl_2Dpt_t> perimeter = {sbpl_2Dpt_t(-a, -b), sbpl_2Dpt_t(a, -b), sbpl_2Dpt_t(a, b),
                                          sbpl_2Dpt_t(-a, b)};
    CostedEnvironment env;
    if (!env.InitializeEnv(argv[1], perimeter, argv[2])) {
        std::fprintf(stderr, "SBPL could not read %s and %s\n", argv[1], argv[2]);
        return 2;
    }
    if (env.set_costs(argv[3]) < 0) {
        std::fprintf(stderr, "an action of %s has no cost in %s\n", argv[2], argv[3]);
        return 2;
    }
    MDPConfig mdp;
    if (!env.InitializeMDPCfg(&mdp)) return 2;
    const double build_s = seconds_since(t0);

    const auto t1 = std::chrono::steady_clock::now();
    ARAPlanner planner(&env, true);
    planner.set_start(mdp.startstateid);
    planner.set_goal(mdp.goalstateid);
    ReplanParams params(600.0);
    params.initial_eps = std::atof(argv[6]);
    params.dec_eps = std::atof(argv[7]);
    params.final_eps = 1.0;
    params.return_first_solution = false;
    std::vector<int> path;
    int cost = 0;
    const int found = planner.replan(&path, params, &cost);
    const double search_s = seconds_since(t1);
    std::vector<PlannerStats> stats;
    planner.get_search_stats(&stats);
    const double total_s = seconds_since(t0);
    std::printf("\n{\"found\": %s, \"cost\": %d, \"final_eps\": %.3f, \"expansions\": %d, "
                "\"first_expansions\": %d, \"first_s\": %.6f, \"first_cost\": %d, \"build_s\": %.6f, "
                "\"search_s\": %.6f, \"cold_s\": %.6f, \"path_states\": %zu, \"vm_hwm_kb\": %ld}\n",
                found ? "true" : "false", cost, planner.get_final_epsilon(), planner.get_n_expands(),
                stats.empty() ? -1 : stats.front().expands, stats.empty() ? -1.0 : stats.front().time,
                stats.empty() ? -1 : stats.front().cost, build_s, search_s, total_s, path.size(), vm_hwm_kb());
    return found ? 0 : 1;
}
