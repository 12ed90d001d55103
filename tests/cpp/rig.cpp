// C++17 rig: the model handle in an RAII class (move-only, copy by dbtd_model_clone),
// errors as exceptions carrying the library's message; runs the baseline case and prints
// the same summary as tests/c/baseline.c. Usage: rig [duration_s [name=value ...]]
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <iomanip>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dbtd.h"

namespace dbtd {

class Error : public std::runtime_error {
public:
    Error(dbtd_status status, const char *message)
        : std::runtime_error(std::string(dbtd_status_name(status)) + ": " + message), status_(status) {}
    dbtd_status status() const { return status_; }

private:
    dbtd_status status_;
};

inline void check(dbtd_status s) {
    if (s != DBTD_STATUS_OK) throw Error(s, dbtd_last_error_message());
}

inline dbtd_params default_params() {
    dbtd_params p{};
    p.struct_size = sizeof p;
    check(dbtd_params_default(&p));
    return p;
}

class Model {
public:
    explicit Model(const dbtd_params &p) { check(dbtd_model_create(&p, &handle_)); }
    Model(const Model &other) { check(dbtd_model_clone(other.handle_, &handle_)); }
    Model(Model &&other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Model &operator=(Model other) noexcept {
        std::swap(handle_, other.handle_);
        return *this;
    }
    ~Model() { dbtd_model_free(handle_); }

    void advance_to(double t) { check(dbtd_model_advance_to(handle_, t)); }
    void advance(double duration) { check(dbtd_model_advance(handle_, duration)); }
    dbtd_outputs outputs() const {
        dbtd_outputs o{};
        o.struct_size = sizeof o;
        check(dbtd_model_outputs(handle_, &o));
        return o;
    }
    std::vector<unsigned char> save() const {
        size_t size = 0;
        check(dbtd_model_state_size(handle_, &size));
        std::vector<unsigned char> bytes(size);
        check(dbtd_model_save_state(handle_, bytes.data(), bytes.size(), &size));
        return bytes;
    }
    void restore(const std::vector<unsigned char> &bytes) {
        check(dbtd_model_restore_state(handle_, bytes.data(), bytes.size()));
    }
    bool valid() const { return handle_ != nullptr; }

private:
    dbtd_model *handle_ = nullptr;
};

}  // namespace dbtd

static int fail(const char *what) {
    std::cerr << "rig: check failed: " << what << "\n";
    return 1;
}

int main(int argc, char **argv) try {
    const double pi = 3.14159265358979323846;
    double duration = argc > 1 ? std::atof(argv[1]) : 30.0;
    dbtd_params p = dbtd::default_params();
    for (int a = 2; a < argc; a++) {
        std::string arg = argv[a];
        auto eq = arg.find('=');
        if (eq == std::string::npos) return fail("override is name=value");
        dbtd::check(dbtd_params_set(&p, arg.substr(0, eq).c_str(), std::atof(arg.c_str() + eq + 1)));
    }

    // Errors surface as exceptions with the library's message.
    try {
        dbtd_params bad = p;
        bad.n_blades = 0;
        dbtd::Model m(bad);
        return fail("invalid parameters accepted");
    } catch (const dbtd::Error &e) {
        if (e.status() != DBTD_STATUS_PARAM_OUT_OF_RANGE) return fail("status of n_blades = 0");
        if (std::string(e.what()).find("n_blades") == std::string::npos) return fail("message names n_blades");
    }

    dbtd::Model model(p);
    // Read after every internal step, as the core's run summary: second half of the run,
    // torsional spectrum from 10 ms means.
    const double sample = p.dt;
    const long n = std::lround(duration / sample);
    const double window_start = 0.5 * duration;
    const long per_block = std::lround(0.01 / sample);
    std::vector<double> omega, means;
    double block_sum = 0.0;
    long in_block = 0;
    long stuck = 0;
    double t0 = 0, z0 = 0, theta0 = 0;
    uint64_t events0 = 0;
    dbtd_outputs o{};
    std::vector<unsigned char> half;
    dbtd_outputs at_half{};
    for (long i = 0; i <= n; i++) {
        if (i > 0) model.advance_to(double(i) * sample);
        o = model.outputs();
        if (i == n / 2) {
            half = model.save();
            at_half = o;
        }
        if (o.time + 1e-9 >= window_start) {
            if (omega.empty()) {
                t0 = o.time;
                z0 = o.z;
                theta0 = o.theta;
                events0 = o.contact_events;
            }
            omega.push_back(o.omega);
            stuck += o.stuck != 0;
            block_sum += o.omega;
            if (++in_block == per_block) {
                means.push_back(block_sum / double(in_block));
                block_sum = 0.0;
                in_block = 0;
            }
        }
    }
    // Copy, move and restore keep the state: the copy replays the second half bitwise.
    dbtd::Model copy = model;
    dbtd::Model moved = std::move(copy);
    if (copy.valid() || !moved.valid()) return fail("move leaves the source empty");
    moved.restore(half);
    if (moved.outputs().time != at_half.time) return fail("restore goes back in time");
    moved.advance_to(o.time);
    dbtd_outputs replay = moved.outputs();
    if (replay.theta != o.theta || replay.z != o.z || replay.omega != o.omega) return fail("replay is bitwise");

    const double window = o.time - t0;
    double f = 0, lvii = 0;
    dbtd::check(dbtd_dominant_frequency(means.data(), means.size(), double(per_block) * sample, &f));
    dbtd_stick_slip ss{};
    ss.struct_size = sizeof ss;
    if (f > 0) {
        dbtd::check(dbtd_stick_slip_indices(omega.data(), omega.size(), sample, f, p.omega0, &ss));
        dbtd::check(dbtd_lvii(o.contact_events - events0, window, f, &lvii));
    }
    std::cout << std::setprecision(17);
    std::cout << "duration=" << o.time << "\n";
    std::cout << "window_start=" << t0 << "\n";
    std::cout << "mean_rop_m_per_h=" << (o.z - z0) / window * 3600.0 << "\n";
    std::cout << "mean_rpm=" << (o.theta - theta0) / window * 30.0 / pi << "\n";
    std::cout << "stick_fraction=" << double(stuck) / double(omega.size()) << "\n";
    std::cout << "f_torsional_hz=" << f << "\n";
    std::cout << "ssi=" << ss.ssi << "\n";
    std::cout << "ssfi=" << ss.ssfi << "\n";
    std::cout << "lvii=" << lvii << "\n";
    std::cout << "contact_events=" << (o.contact_events - events0) << "\n";
    std::cout << "rig: passed\n";
    return 0;
} catch (const std::exception &e) {
    std::cerr << "rig: " << e.what() << "\n";
    return 1;
}
