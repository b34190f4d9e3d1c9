/* A closed loop in C: the flight controller (f64 and f32) flies the
 * simulator's plant to a set point and along the paper's circle, and the
 * API refuses bad input with a code and a message. Exit code 0 on success. */
#include "hsmc.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;
#define CHECK(cond, ...)                                  \
    do {                                                  \
        if (!(cond)) {                                    \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                 \
            fprintf(stderr, "\n");                        \
            failures++;                                   \
        }                                                 \
    } while (0)

/* Flies `controller` for `seconds` towards `scenario`'s reference, plant
 * and flight controller both on the TOML text `config` (NULL for the
 * defaults); returns the final position error (m), or -1 on an API error. */
static double fly_on(const char *config, const char *controller, enum HsmcPrecision precision,
                     const char *scenario, double seconds) {
    HsmcFlightController *fc = NULL;
    HsmcPlant *plant = NULL;
    char msg[256];
    if (hsmc_fc_new(controller, config, precision, &fc) != HSMC_OK ||
        hsmc_plant_new(config, 1, &plant) != HSMC_OK) {
        hsmc_last_error(msg, sizeof msg);
        fprintf(stderr, "setup: %s\n", msg);
        return -1;
    }
    double ts = 0.0, y[12], x[12], err = 0.0;
    hsmc_plant_period(plant, &ts);
    int steps = (int)lround(seconds / ts);
    HsmcReference r;
    HsmcCommand cmd;
    for (int k = 0; k <= steps; k++) {
        hsmc_scenario_reference(scenario, k * ts, &r);
        hsmc_plant_measure(plant, y);
        if (hsmc_fc_step(fc, y, 0x0FFF, &r, ts, &cmd) != HSMC_OK) return -1;
        if (k < steps) hsmc_plant_step(plant, &cmd);
    }
    hsmc_plant_state(plant, x);
    for (int i = 0; i < 3; i++) err += (x[i] - r.pos[i]) * (x[i] - r.pos[i]);
    HsmcCounters c;
    hsmc_fc_counters(fc, &c);
    CHECK(c.steps == (uint64_t)steps + 1, "%s: %llu steps", controller, (unsigned long long)c.steps);
    CHECK(c.skipped_channels == 0 && c.invalid_commands == 0, "%s: clean inputs counted", controller);
    hsmc_fc_free(fc);
    hsmc_plant_free(plant);
    return sqrt(err);
}

static double fly(const char *controller, enum HsmcPrecision precision,
                  const char *scenario, double seconds) {
    return fly_on(NULL, controller, precision, scenario, seconds);
}

/* Every airframe of the library's table (a real one is a rigid body
 * flying its tuned gains) holds the square's first set point with SE3. */
static void airframes(void) {
    char name[32], toml[128];
    size_t n = 0;
    for (size_t i = 0; hsmc_airframe_name(i, name, sizeof name) > 0; i++, n++) {
        snprintf(toml, sizeof toml, "[vehicle]\nairframe = \"%s\"\n", name);
        double e = fly_on(toml, "se3", HsmcPrecision_F64, "square", 9.99);
        printf("airframe %s: final position error %.4f m\n", name, e);
        CHECK(e >= 0 && e < 0.05, "%s reaches (3, 3, 3): %g m", name, e);
    }
    CHECK(n >= 3, "the table lists %zu airframes", n);
}

static void bad_input(void) {
    HsmcFlightController *fc = NULL;
    char msg[256];
    CHECK(hsmc_fc_new("lqr", NULL, HsmcPrecision_F64, &fc) == HSMC_INVALID_ARGUMENT, "unknown controller");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "controller: unknown 'lqr'") != NULL, "message: %s", msg);
    CHECK(hsmc_fc_new("pid", "[ekf]\nr = 3\n", HsmcPrecision_F64, &fc) == HSMC_INVALID_CONFIG, "bad TOML");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "line 2") != NULL, "message names the line: %s", msg);
    /* Valid TOML the flight loop cannot fly, and a value out of range:
       configuration errors too, naming the setting. */
    CHECK(hsmc_fc_new("pid", "[simulation]\nestimate_delay = 1\n", HsmcPrecision_F64, &fc) == HSMC_INVALID_CONFIG,
          "estimate delay");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "simulation.estimate_delay") != NULL, "message names the setting: %s", msg);
    CHECK(hsmc_fc_new("ahsmc", "[ekf]\ngate_probability = 1.5\n", HsmcPrecision_F32, &fc) == HSMC_INVALID_CONFIG,
          "gate probability");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "gate_probability") != NULL, "message names the setting: %s", msg);
    CHECK(hsmc_fc_new("pid", NULL, HsmcPrecision_F64, NULL) == HSMC_INVALID_ARGUMENT, "null out");
    /* A precision outside the enum is refused (it is read as an integer). */
    CHECK(hsmc_fc_new("pid", NULL, (HsmcPrecision)7, &fc) == HSMC_INVALID_ARGUMENT, "precision 7");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "precision: 7") != NULL && strlen(msg) < 300, "message: %s", msg);
    /* A finite command that overflows the plant's state is refused and
       the state kept, as the simulator reports a divergence. */
    HsmcPlant *plant = NULL;
    CHECK(hsmc_plant_new(NULL, 1, &plant) == HSMC_OK, "plant");
    double before[12], after[12];
    hsmc_plant_state(plant, before);
    HsmcCommand huge = {0};
    huge.fz = 1e308;
    CHECK(hsmc_plant_step(plant, &huge) == HSMC_INVALID_ARGUMENT, "1e308 thrust");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "not finite") != NULL, "message: %s", msg);
    hsmc_plant_state(plant, after);
    CHECK(memcmp(before, after, sizeof before) == 0, "state kept");
    hsmc_plant_free(plant);
    CHECK(hsmc_fc_step(NULL, NULL, 0, NULL, 0.01, NULL) == HSMC_INVALID_ARGUMENT, "null fc");
    hsmc_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "fc: null pointer") != NULL, "message: %s", msg);

    /* A NaN measurement is skipped and counted, the command stays finite. */
    CHECK(hsmc_fc_new("chsmc", NULL, HsmcPrecision_F32, &fc) == HSMC_OK, "chsmc f32");
    double y[12] = {0};
    y[2] = NAN;
    HsmcReference r = {{1, 1, 1, 0}, {0}, {0}, {0}};
    HsmcCommand cmd;
    CHECK(hsmc_fc_step(fc, y, 0x0FFF, &r, 0.01, &cmd) == HSMC_OK, "step");
    HsmcCounters c;
    hsmc_fc_counters(fc, &c);
    CHECK(c.skipped_channels == 1 && cmd.measurement_rejected, "NaN skipped");
    CHECK(isfinite(cmd.fz) && isfinite(cmd.rotor_speed[0]), "finite command");
    hsmc_fc_free(fc);
    hsmc_fc_free(NULL);
}

/* An IMU flight controller on `suite`'s settings holding a hover from
 * synthetic samples: the IMU reads gravity at 500 Hz, a fix gives the pose
 * (0, 0, 1) at 100 Hz, 20 ms late (within every suite's horizon); what the
 * calls returned is or-ed into *bad. NULL if it could not be made. */
static HsmcImuFlightController *hover_on(const char *suite, HsmcCommand *cmd, int *bad) {
    char toml[512], msg[256];
    snprintf(toml, sizeof toml,
             "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n"
             "[sensors]\nsuite = \"%s\"\n[estimator]\nkind = \"imu\"\n"
             "[initial]\nestimate = [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n", suite);
    HsmcImuFlightController *fc = NULL;
    if (hsmc_imu_fc_new("se3", toml, &fc) != HSMC_OK) {
        hsmc_last_error(msg, sizeof msg);
        CHECK(0, "imu setup on %s: %s", suite, msg);
        return NULL;
    }
    const double gyro[3] = {0, 0, 0}, accel[3] = {0, 0, 9.81};
    const double p[3] = {0, 0, 1}, sp[3] = {1e-3, 1e-3, 1e-3}, q[4] = {1, 0, 0, 0}, sq = 5e-3;
    HsmcReference r = {{0, 0, 1, 0}, {0}, {0}, {0}};
    *bad = 0;
    for (int k = 1; k <= 1000; k++) {
        double t = k * 0.002;
        *bad |= hsmc_imu_fc_push_imu(fc, t, gyro, accel);
        if (k % 5 == 0 && k > 10) {
            *bad |= hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Position, t - 0.02, p, sp);
            *bad |= hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Attitude, t - 0.02, q, &sq);
            *bad |= hsmc_imu_fc_control(fc, &r, cmd);
        }
    }
    return fc;
}

/* The hover on motion capture; refused input is counted. */
static void imu_hover(void) {
    HsmcCommand cmd;
    int bad;
    HsmcImuFlightController *fc = hover_on("mocap", &cmd, &bad);
    if (!fc) return;
    const double g = 9.81, gyro[3] = {0, 0, 0}, accel[3] = {0, 0, g};
    const double p[3] = {0, 0, 1}, sp[3] = {1e-3, 1e-3, 1e-3}, sq = 5e-3;
    HsmcReference r = {{0, 0, 1, 0}, {0}, {0}, {0}};
    CHECK(bad == HSMC_OK, "every sample and fix taken: %d", bad);
    double x[12];
    hsmc_imu_fc_estimate(fc, x);
    printf("imu hover: z %.4f m, fz %.4f N\n", x[2], cmd.fz);
    CHECK(fabs(x[2] - 1.0) < 1e-3 && fabs(x[0]) < 1e-3, "holds the pose: z %g", x[2]);
    CHECK(fabs(cmd.fz - 0.5 * g) < 0.05, "hover thrust of 0.5 kg: %g N", cmd.fz);
    CHECK(hsmc_imu_fc_push_imu(fc, 1.0, gyro, accel) == HSMC_REFUSED, "an old sample is refused");
    CHECK(hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Position, 0.5, p, sp) == HSMC_REFUSED, "a late fix is refused");
    CHECK(hsmc_imu_fc_push_aiding(fc, 9, 2.0, p, sp) == HSMC_INVALID_ARGUMENT, "an unknown kind");
    /* What no sensor gives: refused, counted per kind, the estimate finite. */
    const double spin[3] = {1e308, 0, 0}, zero_q[4] = {0, 0, 0, 0}, down[3] = {0, 0, -0.43};
    const double neg[3] = {1e-3, -1e-3, 1e-3};
    CHECK(hsmc_imu_fc_push_imu(fc, 2.002, spin, accel) == HSMC_REFUSED, "beyond full scale");
    CHECK(hsmc_imu_fc_push_imu(fc, 1e300, gyro, accel) == HSMC_REFUSED, "a sample far ahead");
    CHECK(hsmc_imu_fc_push_imu(fc, 2.002, gyro, accel) == HSMC_OK, "the next sample on time");
    CHECK(hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Attitude, 1.99, zero_q, &sq) == HSMC_REFUSED, "a zero quaternion");
    CHECK(hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Position, 1.99, p, neg) == HSMC_REFUSED, "sigma < 0");
    CHECK(hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Magnetometer, 1.99, down, &sq) == HSMC_REFUSED, "a vertical field");
    HsmcInsStats st;
    hsmc_imu_fc_stats(fc, &st);
    CHECK(st.imu_samples == 1001 && st.imu_refused == 3 && st.late == 1, "counted: %llu %llu %llu",
          (unsigned long long)st.imu_samples, (unsigned long long)st.imu_refused, (unsigned long long)st.late);
    CHECK(st.imu_out_of_range == 1 && st.imu_timing == 1 && st.imu_resyncs == 0, "IMU refusals by kind");
    CHECK(st.implausible[HsmcAidKind_Attitude] == 1 && st.implausible[HsmcAidKind_Position] == 1
              && st.implausible[4] == 1 && st.refused == 0,
          "implausible by kind");
    /* Fused and rejected per kind (position, velocity, attitude, height,
     * heading, constant-position pseudo-measurement), component by
     * component: 198 position fixes of 3 components and as many attitude
     * fixes of 3 (k = 15, 20, ..., 1000, each taken 20 ms before it came,
     * the horizon, so fused as it comes); nothing else. */
    const uint64_t fused[6] = {3 * 198, 0, 3 * 198, 0, 0, 0};
    for (int i = 0; i < 6; i++) {
        CHECK(st.fused[i] == fused[i] && st.rejected[i] == 0, "kind %d: fused %llu (want %llu), rejected %llu", i,
              (unsigned long long)st.fused[i], (unsigned long long)fused[i], (unsigned long long)st.rejected[i]);
    }
    /* A fix 1 m off on every axis (1000 sigma) is rejected by the gate,
     * its three components counted, nothing more fused. */
    const double off[3] = {1, -1, 2};
    CHECK(hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Position, 1.995, off, sp) == HSMC_OK, "an outlier is taken");
    for (int k = 1; k <= 20; k++) bad |= hsmc_imu_fc_push_imu(fc, 2.002 + 0.002 * k, gyro, accel);
    HsmcInsStats after;
    hsmc_imu_fc_stats(fc, &after);
    CHECK(after.rejected[HsmcAidKind_Position] == 3 && after.fused[HsmcAidKind_Position] == 3 * 198
              && after.fused[HsmcAidKind_Attitude] == 3 * 198 && after.imu_samples == 1021 && bad == HSMC_OK,
          "the outlier rejected: rejected %llu, fused %llu/%llu",
          (unsigned long long)after.rejected[0], (unsigned long long)after.fused[0], (unsigned long long)after.fused[2]);
    /* The loop's own counters: 198 control periods; a non-finite
     * reference is counted and replaced by the last finite one (the same
     * command as for it); a yaw reference so far off that the rotor speeds
     * it needs overflow is counted and the last command applied again. */
    HsmcCounters c;
    CHECK(hsmc_imu_fc_counters(NULL, &c) == HSMC_INVALID_ARGUMENT, "counters of no controller");
    CHECK(hsmc_imu_fc_counters(fc, NULL) == HSMC_INVALID_ARGUMENT, "counters into nowhere");
    CHECK(hsmc_imu_fc_counters(fc, &c) == HSMC_OK, "counters");
    CHECK(c.steps == 198 && c.invalid_reference == 0 && c.invalid_commands == 0, "counters: %llu steps",
          (unsigned long long)c.steps);
    HsmcCommand held, nan_cmd, far_cmd;
    hsmc_imu_fc_control(fc, &r, &held);
    HsmcReference nan_r = {{0, NAN, 1, 0}, {0}, {0}, {0}};
    hsmc_imu_fc_control(fc, &nan_r, &nan_cmd);
    HsmcReference far_r = {{0, 0, 1, 1e308}, {0, 0, 0, -1e308}, {0}, {0}};
    hsmc_imu_fc_control(fc, &far_r, &far_cmd);
    hsmc_imu_fc_counters(fc, &c);
    CHECK(c.steps == 201 && c.invalid_reference == 1 && c.invalid_commands == 1 && c.skipped_channels == 0
              && c.gate_rejections == 0,
          "counters: %llu steps, %llu invalid references, %llu invalid commands", (unsigned long long)c.steps,
          (unsigned long long)c.invalid_reference, (unsigned long long)c.invalid_commands);
    CHECK(nan_cmd.fz == held.fz && nan_cmd.torque[2] == held.torque[2], "the last finite reference flown");
    CHECK(far_cmd.fz == nan_cmd.fz && far_cmd.rotor_speed[0] == nan_cmd.rotor_speed[0], "the last command again");
    hsmc_imu_fc_estimate(fc, x);
    CHECK(isfinite(x[0]) && fabs(x[2] - 1.0) < 1e-3, "still finite and holding: z %g", x[2]);
    hsmc_imu_fc_free(fc);
    CHECK(hsmc_imu_fc_new("se3", NULL, &fc) == HSMC_INVALID_CONFIG, "the paper's estimator is refused");
}

/* An accelerometer stuck at 9 m/s² on z (cut below g) in hover: flagged
 * as clipped on z (bit 2), the estimate leans on the fixes and stays
 * closer to them than when the same samples come unflagged or flagged
 * on x. */
static double imu_clipped_error(uint8_t clipping) {
    const char *toml =
        "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n"
        "[sensors]\nsuite = \"mocap\"\n[estimator]\nkind = \"imu\"\n"
        "[initial]\nestimate = [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n";
    HsmcImuFlightController *fc = NULL;
    if (hsmc_imu_fc_new("se3", toml, &fc) != HSMC_OK) {
        CHECK(0, "imu setup for clipping");
        return 1e9;
    }
    const double gyro[3] = {0, 0, 0}, accel[3] = {0, 0, 9.0};
    const double p[3] = {0, 0, 1}, sp[3] = {1e-3, 1e-3, 1e-3}, q[4] = {1, 0, 0, 0}, sq = 5e-3;
    int bad = 0;
    double worst = 0.0, x[12];
    for (int k = 1; k <= 500; k++) {
        double t = k * 0.002;
        bad |= hsmc_imu_fc_push_imu_clipped(fc, t, gyro, accel, clipping);
        if (k % 5 == 0 && k > 10) {
            bad |= hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Position, t - 0.02, p, sp);
            bad |= hsmc_imu_fc_push_aiding(fc, HsmcAidKind_Attitude, t - 0.02, q, &sq);
        }
        hsmc_imu_fc_estimate(fc, x);
        worst = fmax(worst, fabs(x[2] - 1.0));
    }
    CHECK(bad == HSMC_OK, "clipped samples taken: %d", bad);
    hsmc_imu_fc_free(fc);
    return worst;
}

/* Every suite of the library's sensor table but the paper's makes an IMU
 * flight controller from its settings (its horizon is the suite's longest
 * delay), which holds the hover on the samples and fixes of imu_hover. */
static void imu_suites(void) {
    char suite[32];
    size_t n = 0;
    for (size_t i = 1; hsmc_sensor_suite_name(i, suite, sizeof suite) > 0; i++, n++) {
        HsmcCommand cmd;
        int bad;
        HsmcImuFlightController *fc = hover_on(suite, &cmd, &bad);
        if (!fc) continue;
        double x[12];
        hsmc_imu_fc_estimate(fc, x);
        printf("imu suite %s: z %.4f m\n", suite, x[2]);
        CHECK(bad == HSMC_OK && fabs(x[2] - 1.0) < 1e-3, "suite %s holds the pose: %d, z %g", suite, bad, x[2]);
        hsmc_imu_fc_free(fc);
    }
    CHECK(n >= 2, "the table lists %zu IMU suites", n);
}

/* The firmware's flight loop (hsmc_fc32_*: floats, in a static the
 * caller gives, no allocation) is the host's f32 one to the bit: every
 * controller flies the square's first second on the simulator's plant
 * through both, same measurements. */
static HsmcFc32Memory firmware_memory;

static void firmware_api(void) {
    char name[32];
    for (size_t i = 0; hsmc_controller_name(i, name, sizeof name) > 0; i++) {
        HsmcFlightController *fc = NULL;
        HsmcPlant *plant = NULL;
        if (hsmc_fc_new(name, NULL, HsmcPrecision_F32, &fc) != HSMC_OK ||
            hsmc_plant_new(NULL, 1, &plant) != HSMC_OK ||
            hsmc_fc32_create(&firmware_memory, name, "paper") != HSMC_OK) {
            CHECK(0, "%s: setup", name);
            return;
        }
        double ts = 0.0, y[12];
        hsmc_plant_period(plant, &ts);
        int same = 1;
        for (int k = 0; k < 100; k++) {
            HsmcReference r;
            HsmcReference32 r32;
            HsmcCommand cmd;
            HsmcCommand32 cmd32;
            float y32[12], x32[12];
            double x[12];
            hsmc_scenario_reference("square", k * ts, &r);
            for (int j = 0; j < 4; j++) {
                r32.pos[j] = (float)r.pos[j];
                r32.vel[j] = (float)r.vel[j];
                r32.acc[j] = (float)r.acc[j];
                r32.jerk[j] = (float)r.jerk[j];
            }
            hsmc_plant_measure(plant, y);
            for (int j = 0; j < 12; j++) y32[j] = (float)y[j];
            CHECK(hsmc_fc_step(fc, y, 0x0FFF, &r, ts, &cmd) == HSMC_OK, "%s: host step", name);
            CHECK(hsmc_fc32_step(&firmware_memory, y32, 0x0FFF, &r32, (float)ts, &cmd32) == HSMC_OK,
                  "%s: firmware step", name);
            hsmc_fc_estimate(fc, x);
            hsmc_fc32_estimate(&firmware_memory, x32);
            same &= cmd.fz == (double)cmd32.fz && cmd.saturated == cmd32.saturated;
            for (int j = 0; j < 3; j++) same &= cmd.torque[j] == (double)cmd32.torque[j];
            for (int j = 0; j < 4; j++) same &= cmd.rotor_speed[j] == (double)cmd32.rotor_speed[j];
            for (int j = 0; j < 12; j++) same &= x[j] == (double)x32[j];
            hsmc_plant_step(plant, &cmd);
        }
        CHECK(same, "%s: the firmware's f32 loop differs from the host's", name);
        hsmc_fc_free(fc);
        hsmc_plant_free(plant);
    }
    static HsmcFc32Memory never_created;
    float y32[12] = {0};
    HsmcReference32 r32;
    memset(&r32, 0, sizeof r32);
    HsmcCommand32 c32;
    CHECK(hsmc_fc32_step(&never_created, y32, 0x0FFF, &r32, 0.01f, &c32) == HSMC_INVALID_ARGUMENT,
          "an uncreated flight loop stepped");
    CHECK(hsmc_fc32_create(&never_created, "ahsmc", "mars") == HSMC_INVALID_ARGUMENT,
          "an unknown airframe accepted");
    CHECK(sizeof(HsmcFc32Memory) == HSMC_FC32_MEMORY_BYTES && __alignof__(HsmcFc32Memory) == 8,
          "the memory's layout: %zu bytes", sizeof(HsmcFc32Memory));
    printf("firmware api: every controller's f32 loop is the host's to the bit\n");
}

static void imu_clipping(void) {
    double z = imu_clipped_error(4), none = imu_clipped_error(0), x = imu_clipped_error(1);
    printf("imu clipping: worst height error %.5f m flagged on z, %.5f unflagged, %.5f on x\n", z, none, x);
    CHECK(z < 0.5 * none && z < 0.5 * x, "the z flag reaches the filter: %g, %g, %g", z, none, x);
}

/* Every controller alone on the Crazyflie, true state in: at hover on the
 * set point it asks for thrust near the weight and no moment worth
 * speaking of; bad input is refused and leaves it usable. */
static void step_controllers(void) {
    const char *cf = "[vehicle]\nairframe = \"crazyflie\"\n";
    const double weight = 0.03 * 9.81;
    double hover[13] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0};
    HsmcStepReference r = {{0, 0, 1}, {0, 0, 0}, {0, 0, 0}, 0.0, 0.0};
    char name[32];
    CHECK(hsmc_controller_on_paper_vehicle("ahsmc") == 1, "ahsmc flies the paper vehicle");
    CHECK(hsmc_controller_on_paper_vehicle("mellinger") == 0, "mellinger flies real airframes");
    CHECK(hsmc_controller_on_paper_vehicle("lqr") == -1 && hsmc_controller_on_paper_vehicle(NULL) == -1,
          "unknown names");
    for (size_t i = 0; hsmc_controller_name(i, name, sizeof name) > 0; i++) {
        HsmcController *c = NULL;
        if (hsmc_controller_new(name, cf, &c) != HSMC_OK) {
            CHECK(0, "%s: hsmc_controller_new: %s", name, "setup");
            continue;
        }
        HsmcWrench w;
        int ok = 1;
        /* INDI's thrust is incremental from zero: a second of steps below
         * the set point, as a take-off, before the hover. */
        double below[13];
        memcpy(below, hover, sizeof below);
        below[2] = 0.5;
        for (int k = 0; k < 100 && ok; k++) ok = hsmc_controller_control(c, 0.01 * k, below, &r, &w) == HSMC_OK;
        ok = ok && hsmc_controller_control(c, 1.0, hover, &r, &w) == HSMC_OK;
        CHECK(ok && w.thrust > 0 && w.thrust < 2 * weight, "%s hovers: thrust %g N", name, w.thrust);
        CHECK(fabs(w.torque[0]) < 1e-4 && fabs(w.torque[1]) < 1e-4 && fabs(w.torque[2]) < 1e-4,
              "%s hovers level: %g %g %g N m", name, w.torque[0], w.torque[1], w.torque[2]);
        double bad[13];
        memcpy(bad, hover, sizeof bad);
        bad[11] = NAN;
        CHECK(hsmc_controller_control(c, 1.5, bad, &r, &w) == HSMC_INVALID_ARGUMENT, "%s: NaN state", name);
        bad[11] = 0.0;
        bad[6] = 2.0;
        CHECK(hsmc_controller_control(c, 1.5, bad, &r, &w) == HSMC_INVALID_ARGUMENT, "%s: quaternion", name);
        CHECK(hsmc_controller_control(c, 0.5, hover, &r, &w) == HSMC_INVALID_ARGUMENT, "%s: time backwards", name);
        CHECK(hsmc_controller_control(c, 1.5, NULL, &r, &w) == HSMC_INVALID_ARGUMENT, "%s: NULL state", name);
        CHECK(hsmc_controller_reset(c) == HSMC_OK && hsmc_controller_control(c, 0.0, hover, &r, &w) == HSMC_OK,
              "%s: usable after reset", name);
        hsmc_controller_free(c);
    }
    HsmcController *c = NULL;
    CHECK(hsmc_controller_new("lqr", NULL, &c) == HSMC_INVALID_ARGUMENT && c == NULL, "unknown controller");
    hsmc_controller_free(NULL);
}

int main(void) {
    /* Square scenario: the first set point (3, 3, 3) m held for 10 s, by
     * every controller the library's table lists. */
    char name[32];
    size_t n = 0;
    for (size_t i = 0; hsmc_controller_name(i, name, sizeof name) > 0; i++, n++) {
        /* The firmware and PX4 controllers fly real airframes (below). */
        if (hsmc_controller_on_paper_vehicle(name) != 1) continue;
        double e64 = fly(name, HsmcPrecision_F64, "square", 9.99);
        double e32 = fly(name, HsmcPrecision_F32, "square", 9.99);
        printf("%s: final position error %.4f m (f64), %.4f m (f32)\n", name, e64, e32);
        CHECK(e64 >= 0 && e64 < 0.05, "%s f64 reaches (3, 3, 3): %g m", name, e64);
        CHECK(e32 >= 0 && fabs(e32 - e64) < 1e-4, "%s f32 as f64: %g vs %g", name, e32, e64);
    }
    CHECK(n >= 5, "the table lists %zu controllers", n);
    CHECK(hsmc_controller_name(0, name, 3) == 5 && strcmp(name, "ah") == 0, "a short buffer: %s", name);
    CHECK(hsmc_controller_name(n, name, sizeof name) == 0, "past the end");
    /* Scenario 2, the circle, for 20 s: with the paper's gains the HSMCs
     * fly a larger circle (published RMSE 0.57 m in x), so the error stays
     * below 0.5 m but does not vanish. */
    double e = fly("ihsmc", HsmcPrecision_F64, "trajectory", 20.0);
    printf("ihsmc on the circle after 20 s: %.4f m\n", e);
    CHECK(e >= 0 && e < 0.5, "ihsmc tracks the circle: %g m", e);
    bad_input();
    imu_hover();
    imu_suites();
    imu_clipping();
    airframes();
    firmware_api();
    step_controllers();
    if (failures) fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
