// The scene read of an episode straight from libsumo's C++ API (warnsim/sumo/direct.py).
//
// Python's libsumo is a SWIG wrapper around SUMO's C++ API (libsumo::Vehicle::getSpeed ...),
// compiled into the _libsumo.so it imports. This library calls the same functions of that
// same loaded object (dlopen with RTLD_NOLOAD: no second SUMO), resolved by their mangled
// names, so that one call per step sets the ego's speed, steps SUMO and reads every vehicle
// of the scene into arrays: the values the subscriptions return (the same getters), without a
// subscription's result objects or the Python dictionaries they are converted into.
//
// Built on first use by direct.py with the machine's C++ compiler; nothing here includes
// SUMO's headers: the signatures are those of libsumo/Vehicle.h and Simulation.h.

#include <dlfcn.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <string>
#include <unordered_map>
#include <vector>

namespace {

typedef double (*DoubleGetter)(const std::string&);
typedef int (*IntGetter)(const std::string&);
typedef std::string (*StringGetter)(const std::string&);
typedef void (*DoubleSetter)(const std::string&, double);
typedef void (*Step)(double);
typedef void (*LaneSetter)(const std::string&, int, double);

// libsumo::TraCICollision (libsumo/TraCIDefs.h of SUMO 1.28, which pyproject pins): a plain
// struct, laid out as there, so that getCollisions' vector is read and freed as libsumo built it
struct TraCICollision {
    std::string collider;
    std::string victim;
    std::string colliderType;
    std::string victimType;
    double colliderSpeed;
    double victimSpeed;
    std::string type;
    std::string lane;
    double pos;
};
typedef std::vector<TraCICollision> (*Collisions)();

DoubleGetter lane_position, speed, acceleration, lateral_speed, lateral_lane_position;
IntGetter lane_index;
StringGetter road_id;
DoubleSetter set_speed, change_sublane;
LaneSetter change_lane;
Step step;
Collisions collisions;

std::vector<std::string> ids;                  // the ego first
std::unordered_map<std::string, int64_t> edge_index;
std::vector<double> offsets;                   // per edge: its start on the route frame
std::vector<std::vector<double>> centres;      // per edge: its lanes' centres
std::string error;
double* bound_out = nullptr;                   // ws_buffers: the buffers ws_call's step reads into
int64_t* bound_lane = nullptr;
int64_t* bound_edge = nullptr;
int64_t bound_n = -1;

#define STRING "RKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEE"

template <typename F>
bool resolve(void* lib, F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(lib, name));
    return f != nullptr;
}

// ws_read, or (light 1) without what the compiled loop does not read between two decisions:
// every lateral speed, and the ego's acceleration and lateral position (its y); light 2: the
// same with the ego's acceleration (where a decision in the loop follows: its tree's start).
int64_t read_all(double* out, int64_t* lane, int64_t* edge, int64_t n_out, int light) {
    const int64_t n = static_cast<int64_t>(ids.size());
    if (n_out != n) {  // buffers of another binding: writing would overrun them
        error = "the buffers hold " + std::to_string(n_out) + " vehicles, the binding " +
            std::to_string(n);
        return -1;
    }
    int64_t bad = 0;
    for (int64_t i = 0; i < n; ++i) {
        const std::string& vid = ids[i];
        try {
            const double p = lane_position(vid);
            out[2 * n + i] = speed(vid);
            const bool all = light == 0 || i > 0;  // the others' y and a are the loop's
            if (all || light == 2) out[3 * n + i] = acceleration(vid);
            if (light == 0) out[4 * n + i] = lateral_speed(vid);
            const double py = all ? lateral_lane_position(vid) : 0.0;
            const int li = lane_index(vid);
            lane[i] = li;
            auto it = edge_index.find(road_id(vid));
            if (it == edge_index.end()) {
                edge[i] = -1;
                ++bad;
                continue;
            }
            const int64_t e = it->second;
            if (li < 0 || li >= static_cast<int>(centres[e].size())) {
                edge[i] = -3;
                ++bad;
                continue;
            }
            edge[i] = e;
            out[i] = offsets[e] + p;
            if (all) out[n + i] = centres[e][li] + py;
        } catch (...) {  // libsumo's TraCIException: the vehicle is not in the simulation
            edge[i] = -2;
            ++bad;
        }
    }
    return bad;
}

// f(), or -2 when SUMO refused it (error says why).
template <typename F>
int64_t guarded(F&& f) {
    try {
        f();
    } catch (const std::exception& exc) {
        error = exc.what();
        return -2;
    } catch (...) {
        error = "an exception that is not a std::exception";
        return -2;
    }
    return 0;
}

// ws_advance, with read_all's light read if asked.
int64_t advance(double ego_speed, double* out, int64_t* lane, int64_t* edge, int64_t n_out,
                int light) {
    if (n_out != static_cast<int64_t>(ids.size())) return read_all(out, lane, edge, n_out, light);
    const int64_t code = guarded([&] {
        set_speed(ids[0], ego_speed);
        step(0.0);
    });
    return code != 0 ? code : read_all(out, lane, edge, n_out, light);
}

}  // namespace

extern "C" {

// 0: every function found in the loaded library at `path`; 1: it is not loaded; 2: a
// function is missing (another SUMO version's ABI).
int ws_init(const char* path) {
    void* lib = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
    if (lib == nullptr) return 1;
    bool ok = resolve(lib, lane_position, "_ZN7libsumo7Vehicle15getLanePositionE" STRING)
        && resolve(lib, speed, "_ZN7libsumo7Vehicle8getSpeedE" STRING)
        && resolve(lib, acceleration, "_ZN7libsumo7Vehicle15getAccelerationE" STRING)
        && resolve(lib, lateral_speed, "_ZN7libsumo7Vehicle15getLateralSpeedE" STRING)
        && resolve(lib, lateral_lane_position,
                   "_ZN7libsumo7Vehicle22getLateralLanePositionE" STRING)
        && resolve(lib, lane_index, "_ZN7libsumo7Vehicle12getLaneIndexE" STRING)
        && resolve(lib, road_id, "_ZN7libsumo7Vehicle9getRoadIDE" STRING)
        && resolve(lib, set_speed, "_ZN7libsumo7Vehicle8setSpeedE" STRING "d")
        && resolve(lib, step, "_ZN7libsumo10Simulation4stepEd")
        && resolve(lib, change_lane, "_ZN7libsumo7Vehicle10changeLaneE" STRING "id")
        && resolve(lib, change_sublane, "_ZN7libsumo7Vehicle13changeSublaneE" STRING "d")
        && resolve(lib, collisions, "_ZN7libsumo10Simulation13getCollisionsEv");
    return ok ? 0 : 2;
}

// The vehicles to read (the ego first) and the route frame: edge e starts at offsets[e] and
// its lanes' centres are centres[starts[e] .. starts[e + 1]).
void ws_bind(const char** vids, int64_t n, const char** edges, int64_t n_edges,
             const double* edge_offsets, const double* lane_centres, const int64_t* starts) {
    ids.assign(vids, vids + n);
    edge_index.clear();
    offsets.assign(edge_offsets, edge_offsets + n_edges);
    centres.assign(n_edges, {});
    for (int64_t e = 0; e < n_edges; ++e) {
        edge_index[edges[e]] = e;
        centres[e].assign(lane_centres + starts[e], lane_centres + starts[e + 1]);
    }
}

// Every vehicle of ws_bind into out (5 rows of n: s on the route frame, y, v, a, lateral
// speed), lane (its lane index) and edge (its edge's index; -1: an edge off the route, -2:
// the vehicle is not in the simulation, -3: a lane index the edge does not have). s and y
// are offsets[e] + lane position and centres[e][lane] + lateral lane position, the sums
// the Python read forms (one IEEE addition each). Returns how many vehicles were not read.
int64_t ws_read(double* out, int64_t* lane, int64_t* edge, int64_t n_out) {
    return read_all(out, lane, edge, n_out, 0);
}

// Set the ego's speed for the coming step, step SUMO and read the scene (ws_read's count);
// -1 when the buffers are not the binding's, -2 when SUMO refused the speed or the step
// (ws_error says why).
int64_t ws_advance(double ego_speed, double* out, int64_t* lane, int64_t* edge,
                   int64_t n_out) {
    return advance(ego_speed, out, lane, edge, n_out, 0);
}

// The buffers ws_call's step reads the scene into (ws_read's; the binding's size).
void ws_buffers(double* out, int64_t* lane, int64_t* edge, int64_t n_out) {
    bound_out = out;
    bound_lane = lane;
    bound_edge = edge;
    bound_n = n_out;
}

// One call of the compiled loop between two decisions (warnsim/sumo/segment.py), on vehicle i
// of the binding (0: the ego):
//   0: set its speed to x;  1: change it to lane int(x) for y s;  2: move it sideways by x m;
//   3: set the ego's speed to x, step SUMO and read the scene into ws_buffers' buffers
//      (ws_advance's count); 5: the same with read_all's light read; 6: read_all's full read
//      alone (after a light one);
//   4: 1 when the ego is the collider or the victim of a collision of the last step, else 0;
//   7: the steady clock's reading in nanoseconds (how long a decision made in the loop took);
//   8: 3 with read_all's light read and the ego's acceleration.
// -2 when SUMO refused the call (ws_error says why), -1 when the buffers are not the binding's.
int64_t ws_call(int64_t op, int64_t i, double x, double y) {
    if (op == 3 || op == 5 || op == 8) {
        return advance(x, bound_out, bound_lane, bound_edge, bound_n,
                       op == 3 ? 0 : op == 5 ? 1 : 2);
    }
    if (op == 6) return read_all(bound_out, bound_lane, bound_edge, bound_n, 0);
    if (op == 7) {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::steady_clock::now().time_since_epoch()).count();
    }
    if (bound_n != static_cast<int64_t>(ids.size()) || i < 0 || i >= bound_n) {
        error = "vehicle " + std::to_string(i) + " of a binding of " +
            std::to_string(ids.size());
        return -1;
    }
    if (op < 0 || op > 4 || op == 3) {
        error = "unknown operation " + std::to_string(op);
        return -1;
    }
    int64_t hit = 0;
    const int64_t code = guarded([&] {
        if (op == 0) {
            set_speed(ids[i], x);
        } else if (op == 1) {
            change_lane(ids[i], static_cast<int>(x), y);
        } else if (op == 2) {
            change_sublane(ids[i], x);
        } else {
            for (const TraCICollision& c : collisions()) {
                if (c.collider == ids[0] || c.victim == ids[0]) hit = 1;
            }
        }
    });
    return code != 0 ? code : hit;
}

const char* ws_error() { return error.c_str(); }

}  // extern "C"
