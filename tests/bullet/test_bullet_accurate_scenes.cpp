// The engine "bullet-accurate" on the shipped scenes, against truths:
// - every scene in scenes/*.json at dt = 1/60 s over its t_end: the largest
//   world-frame axis angle and relative w_body error <= 1e-5 against RK4 at
//   dt/64 (a reference whose own error is below 1e-7 on these scenes: RK4's
//   error falls as h^4, 16^4 times below the accurate mode's substeps), with
//   no rotation-cap warning (plain Bullet warns on paper-fig3);
// - on paper-fig3 (300 s, damping and tau3) and lagrange-top the energy and
//   C wz drifts equal those of the core's RK4 with the same substeps
//   (emg_accurate_advance chained), and so does their whole history,
//   which plain Bullet's does not.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "bullet_fixture.h"
#include "emgyro/run.h"

namespace {

const double kDt60 = 1.0 / 60.0;
const int kRefDivisions = 64;

struct RunErrors {
    double energy0 = 0, cwz0 = 0;     // J, kg m^2/s: gyro 0's invariants at the start
    double axis = 0;                  // rad: largest angle between the symmetry axes
    double w_rel = 0;                 // largest |w_body - w_ref| / |w_ref|
    double energy_drift = 0;          // J: largest |E(t) - E(0)| of the engine, over the gyros
    double cwz_drift = 0;             // kg m^2/s: largest |C wz(t) - C wz(0)|
    std::vector<double> energy, cwz;  // gyro 0's invariants after each step
    bool warned = false;              // the engine had a warning at the end (Bullet's rotation cap)
};

// Run `engine_name` over the scene at kDt60 to t_end; compare each step with
// RK4 at kDt60 / kRefDivisions.
RunErrors run_scene(const char *scene_name, const char *engine_name)
{
    emg_scene scene;
    load_scene(scene_name, &scene);
    const emg_engine *eng = emg_engine_find(engine_name);
    assert_non_null(eng);
    void *inst = nullptr;
    emg_error err;
    if (eng->create(&scene, &inst, &err) != EMG_OK) fail_msg("%s: %s", engine_name, err.message);
    const int n = scene.gyro_count;
    std::vector<emg_state> ref(static_cast<size_t>(n));
    std::vector<emg_invariants> inv0(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        ref[i] = scene.gyros[i].state0;
        emg_invariants_eval(&scene.gyros[i].model, &ref[i], &inv0[i]);
    }
    RunErrors e;
    e.energy0 = inv0[0].energy;
    e.cwz0 = inv0[0].axial_momentum;
    const long steps = emg_run_steps_for(scene.t_end, kDt60);
    for (long k = 0; k < steps; ++k) {
        if (eng->step(inst, kDt60, &err) != EMG_OK) fail_msg("%s: %s", engine_name, err.message);
        for (int i = 0; i < n; ++i) {
            const emg_model *m = &scene.gyros[i].model;
            assert_int_equal(emg_rk4_integrate(m, &ref[i], kDt60 / kRefDivisions, kRefDivisions, nullptr), EMG_OK);
            emg_state s;
            assert_int_equal(eng->read(inst, i, &s, &err), EMG_OK);
            e.axis = std::max(e.axis, emg_run_axis_error(&s, &ref[i]));
            e.w_rel = std::max(e.w_rel, emg_run_w_body_error(&s, &ref[i]) / emg_vec3_norm(ref[i].w_body));
            emg_invariants inv;
            emg_invariants_eval(m, &s, &inv);
            e.energy_drift = std::max(e.energy_drift, std::fabs(inv.energy - inv0[i].energy));
            e.cwz_drift = std::max(e.cwz_drift, std::fabs(inv.axial_momentum - inv0[i].axial_momentum));
            if (i == 0) {
                e.energy.push_back(inv.energy);
                e.cwz.push_back(inv.axial_momentum);
            }
        }
    }
    e.warned = eng->warning && eng->warning(inst) != nullptr;
    eng->destroy(inst);
    emg_scene_free(&scene);
    return e;
}

// Every scene shipped in scenes/ (sorted names, without ".json").
std::vector<std::string> shipped_scenes()
{
    std::vector<std::string> names;
    for (const auto &entry : std::filesystem::directory_iterator(EMGYRO_SCENES_DIR))
        if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

void test_every_scene_at_60hz(void **)
{
    const std::vector<std::string> names = shipped_scenes();
    assert_true(names.size() >= 8);  // paper-fig3 and the rest
    for (const std::string &name : names) {
        const RunErrors e = run_scene(name.c_str(), "bullet-accurate");
        print_message("%-14s bullet-accurate axis %.3e rad, w_body %.3e relative\n", name.c_str(), e.axis, e.w_rel);
        assert_true(e.axis <= 1e-5);
        assert_true(e.w_rel <= 1e-5);
        assert_false(e.warned);  // an accurate gyro is not counted against Bullet's rotation cap
    }
}

// The core's chain: emg_accurate_advance with the default settings, the drifts over the run.
RunErrors core_chain_drift(const char *scene_name)
{
    emg_scene scene;
    load_scene(scene_name, &scene);
    const emg_model *m = &scene.gyros[0].model;
    const emg_accurate_settings set = emg_accurate_settings_default();
    emg_state s = scene.gyros[0].state0;
    emg_invariants inv0, inv;
    emg_invariants_eval(m, &s, &inv0);
    RunErrors e;
    e.energy0 = inv0.energy;
    e.cwz0 = inv0.axial_momentum;
    const long steps = emg_run_steps_for(scene.t_end, kDt60);
    for (long k = 0; k < steps; ++k) {
        assert_int_equal(emg_accurate_advance(m, &set, &s, kDt60, nullptr, nullptr), EMG_OK);
        emg_invariants_eval(m, &s, &inv);
        e.energy_drift = std::max(e.energy_drift, std::fabs(inv.energy - inv0.energy));
        e.cwz_drift = std::max(e.cwz_drift, std::fabs(inv.axial_momentum - inv0.axial_momentum));
        e.energy.push_back(inv.energy);
        e.cwz.push_back(inv.axial_momentum);
    }
    emg_scene_free(&scene);
    return e;
}

// Largest |a(t) - b(t)| over the run.
double largest_gap(const std::vector<double> &a, const std::vector<double> &b)
{
    assert_int_equal(a.size(), b.size());
    double d = 0;
    for (size_t k = 0; k < a.size(); ++k) d = std::max(d, std::fabs(a[k] - b[k]));
    return d;
}

// paper-fig3 has damping and tau3: its "drift" is the motion of E and C wz
// under them, which both must follow alike, step by step; lagrange-top
// conserves both.
void test_long_run_drift_is_the_cores(void **)
{
    const char *scenes[2] = {"paper-fig3", "lagrange-top"};
    for (const char *name : scenes) {
        const RunErrors a = run_scene(name, "bullet-accurate");
        const RunErrors c = core_chain_drift(name);
        const RunErrors p = run_scene(name, "bullet");
        const double e_gap = largest_gap(a.energy, c.energy), cwz_gap = largest_gap(a.cwz, c.cwz);
        const double e_gap_plain = largest_gap(p.energy, c.energy), cwz_gap_plain = largest_gap(p.cwz, c.cwz);
        print_message("%s: energy drift %.9e (core %.9e, plain bullet %.9e) J, largest |E - E_core| %.3e (plain "
                      "%.3e) J; C wz drift %.9e (core %.9e, plain %.9e), largest gap %.3e (plain %.3e)\n",
                      name, a.energy_drift, c.energy_drift, p.energy_drift, e_gap, e_gap_plain, a.cwz_drift,
                      c.cwz_drift, p.cwz_drift, cwz_gap, cwz_gap_plain);
        // the drifts are the core's, to 1e-6 of the drift or round-off of the invariant (1e-12 of it)
        EMG_ASSERT_NEAR(a.energy_drift, c.energy_drift, 1e-6 * c.energy_drift + 1e-12 * std::fabs(c.energy0));
        EMG_ASSERT_NEAR(a.cwz_drift, c.cwz_drift, 1e-6 * c.cwz_drift + 1e-12 * std::fabs(c.cwz0));
        // and so is the whole history of E and C wz
        assert_true(e_gap <= 1e-6 * c.energy_drift + 1e-12 * std::fabs(c.energy0));
        assert_true(cwz_gap <= 1e-6 * c.cwz_drift + 1e-12 * std::fabs(c.cwz0));
        // plain Bullet's history is not (the check tells them apart)
        assert_true(e_gap_plain > 1e3 * e_gap);
        // paper-fig3 at 60 Hz turns by 1.7 rad per step, past Bullet's cap of pi/4: plain Bullet warns
        if (std::string(name) == "paper-fig3") assert_true(p.warned);
    }
}

}  // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_long_run_drift_is_the_cores),
        cmocka_unit_test(test_every_scene_at_60hz),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
