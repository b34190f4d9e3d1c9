/* The glue (src/hsmc_controller.c) against hsmc's flight loop on the
 * host: a simulated Crazyflie flight (a CSV of `hsmc run`, argv[1]) is
 * given to the glue as the firmware gives it (sensorData_t, state_t and
 * setpoint_t in the firmware's units) and, in SI units, to a second flight
 * loop directly; their commands must agree. Then the setpoint modes, the
 * hold between periods, the PID fallback and the refusals. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "controller.h"
#include "hsmc_cf.h"
#include "hsmc_glue.h"

static int pid_calls;

/* The firmware's PID, stubbed: marks the control it is given. */
void controllerPidInit(void) {}
void controllerPid(control_t *control, const setpoint_t *setpoint,
                   const sensorData_t *sensors, const state_t *state,
                   const stabilizerStep_t stabilizerStep) {
  (void)setpoint;
  (void)sensors;
  (void)state;
  (void)stabilizerStep;
  pid_calls++;
  control->controlMode = controlModeLegacy;
  control->thrust = 1234.0f;
}

static int failures;
#define CHECK(cond, ...)                                                       \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                     \
      fprintf(stderr, __VA_ARGS__);                                            \
      fprintf(stderr, "\n");                                                   \
      failures++;                                                              \
    }                                                                          \
  } while (0)

enum { T, X, Y, Z, PHI, THETA, PSI, XD, YD, ZD, PHID, THETAD, PSID, XR, YR,
       ZR, PSIR, NCOLS };
static const char *names[NCOLS] = {"t",      "x",     "y",     "z",     "phi",
                                   "theta",  "psi",   "xd",    "yd",    "zd",
                                   "phid",   "thetad", "psid", "x_ref", "y_ref",
                                   "z_ref",  "psi_ref"};

/* Body rates of ZYX Euler angles and their rates (the inverse of the
 * map the flight loop applies to the gyro). */
static void body_rates(double phi, double theta, const double rates[3],
                       double out[3]) {
  out[0] = rates[0] - rates[2] * sin(theta);
  out[1] = rates[1] * cos(phi) + rates[2] * cos(theta) * sin(phi);
  out[2] = -rates[1] * sin(phi) + rates[2] * cos(theta) * cos(phi);
}

static const double DEG = 57.29577951308232; /* degrees per rad */

static void fly_the_recorded_flight(const char *path) {
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", path);
    exit(2);
  }
  char line[8192];
  int col[NCOLS];
  for (int i = 0; i < NCOLS; i++) col[i] = -1;
  if (!fgets(line, sizeof line, f)) exit(2);
  int c = 0;
  for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), c++)
    for (int i = 0; i < NCOLS; i++)
      if (strcmp(tok, names[i]) == 0) col[i] = c;
  for (int i = 0; i < NCOLS; i++)
    if (col[i] < 0) {
      fprintf(stderr, "%s: no column %s\n", path, names[i]);
      exit(2);
    }
  static HsmcCfMemory direct;
  CHECK(hsmc_cf_create(&direct), "the direct flight loop was not created");
  controllerOutOfTreeInit();
  CHECK(controllerOutOfTreeTest(), "the glue's flight loop was not created");
  double worst = 0.0;
  int rows = 0;
  const int pid_before = pid_calls;
  control_t held = {0};
  while (fgets(line, sizeof line, f)) {
    double v[NCOLS], cells[256];
    int n = 0;
    for (char *tok = strtok(line, ",\n"); tok && n < 256; tok = strtok(NULL, ",\n"))
      cells[n++] = atof(tok);
    for (int i = 0; i < NCOLS; i++) v[i] = cells[col[i]];
    const double rates[3] = {v[PHID], v[THETAD], v[PSID]};
    double omega[3];
    body_rates(v[PHI], v[THETA], rates, omega);
    /* The firmware's view. */
    state_t state = {0};
    sensorData_t sensors = {0};
    setpoint_t setpoint = {0};
    state.position.x = (float)v[X];
    state.position.y = (float)v[Y];
    state.position.z = (float)v[Z];
    state.velocity.x = (float)v[XD];
    state.velocity.y = (float)v[YD];
    state.velocity.z = (float)v[ZD];
    state.attitude.roll = (float)(v[PHI] * DEG);
    state.attitude.pitch = (float)(-v[THETA] * DEG); /* legacy sign */
    state.attitude.yaw = (float)(v[PSI] * DEG);
    sensors.gyro.x = (float)(omega[0] * DEG);
    sensors.gyro.y = (float)(omega[1] * DEG);
    sensors.gyro.z = (float)(omega[2] * DEG);
    setpoint.mode.x = setpoint.mode.y = setpoint.mode.z = modeAbs;
    setpoint.mode.yaw = modeAbs;
    setpoint.position.x = (float)v[XR];
    setpoint.position.y = (float)v[YR];
    setpoint.position.z = (float)v[ZR];
    setpoint.attitude.yaw = (float)(v[PSIR] * DEG);
    /* hsmc's view, in SI units, without the glue. */
    HsmcCfState si = {
        .position = {(float)v[X], (float)v[Y], (float)v[Z]},
        .velocity = {(float)v[XD], (float)v[YD], (float)v[ZD]},
        .euler = {(float)v[PHI], (float)v[THETA], (float)v[PSI]},
        .body_rate = {(float)omega[0], (float)omega[1], (float)omega[2]},
    };
    HsmcCfReference ref = {
        .position = {(float)v[XR], (float)v[YR], (float)v[ZR]},
        .yaw = (float)v[PSIR],
    };
    HsmcCfCommand want;
    CHECK(hsmc_cf_control(&direct, &si, &ref, 0.01f, &want), "direct step refused");
    const stabilizerStep_t tick = (stabilizerStep_t)(10 * rows);
    if (rows > 0) {
      /* A tick between hsmc's periods holds the last command. */
      control_t between;
      controllerOutOfTree(&between, &setpoint, &sensors, &state, tick - 5);
      CHECK(memcmp(&between, &held, sizeof between) == 0, "row %d: not held", rows);
    }
    control_t got;
    controllerOutOfTree(&got, &setpoint, &sensors, &state, tick);
    held = got;
    CHECK(got.controlMode == controlModeForceTorque, "row %d: mode %d", rows,
          got.controlMode);
    const float g[4] = {got.thrustSi, got.torqueX, got.torqueY, got.torqueZ};
    const float w[4] = {want.thrust, want.torque[0], want.torque[1], want.torque[2]};
    for (int i = 0; i < 4; i++) {
      /* The glue rounds each angle and rate through degrees in f32 (a
       * relative 6e-8 each way), which the flight loop's EKF and law carry
       * into the command: 3e-8 of each output's scale at most over the
       * square (1 N of thrust, 1e-3 N m of torque for a 30 g vehicle);
       * the bound is 30 times that. */
      const double scale = i == 0 ? 1.0 : 1e-3;
      const double d = fabs((double)g[i] - (double)w[i]) / scale;
      if (d > worst) worst = d;
      CHECK(d < 1e-6, "row %d output %d: glue %.9g, direct %.9g", rows, i, g[i], w[i]);
    }
    rows++;
  }
  fclose(f);
  CHECK(rows > 1000, "only %d rows", rows);
  CHECK(pid_calls == pid_before, "the PID flew a position setpoint");
  printf("glue_test: %d periods of %s, the glue's command within %.3g (of 1 N, 1 mN m) of the flight loop's\n",
         rows, path, worst);
}

static void setpoint_modes(void) {
  HsmcCfState now = {.position = {1.0f, 2.0f, 3.0f}, .euler = {0.0f, 0.0f, 1.5707964f}};
  setpoint_t sp = {0};
  CHECK(!hsmcFliesSetpoint(&sp), "an idle setpoint is flown");
  sp.mode.x = sp.mode.y = modeVelocity;
  sp.mode.z = modeAbs;
  sp.mode.yaw = modeVelocity;
  CHECK(hsmcFliesSetpoint(&sp), "a velocity setpoint is not flown");
  sp.velocity.x = 0.5f;
  sp.velocity_body = true;
  sp.position.z = 0.7f;
  sp.attitudeRate.yaw = 90.0f;
  HsmcCfReference r;
  hsmcReferenceOf(&sp, &now, &r);
  CHECK(r.position[0] == 1.0f && r.position[1] == 2.0f && r.position[2] == 0.7f,
        "positions %g %g %g", r.position[0], r.position[1], r.position[2]);
  /* 0.5 m/s forward facing +y is 0.5 m/s along world y. */
  CHECK(fabsf(r.velocity[0]) < 1e-6f && fabsf(r.velocity[1] - 0.5f) < 1e-6f,
        "body velocity turned to %g %g", r.velocity[0], r.velocity[1]);
  CHECK(r.yaw == now.euler[2] && fabsf(r.yaw_rate - 1.5707964f) < 1e-6f,
        "yaw %g rate %g", r.yaw, r.yaw_rate);
  /* An attitude setpoint (manual flight) goes to the PID. */
  setpoint_t att = {0};
  att.mode.z = modeAbs;
  att.mode.roll = att.mode.pitch = modeAbs;
  state_t state = {0};
  sensorData_t sensors = {0};
  control_t control = {0};
  const int before = pid_calls;
  controllerOutOfTree(&control, &att, &sensors, &state, 0);
  CHECK(pid_calls == before + 1 && control.thrust == 1234.0f, "attitude mode not the PID's");
}

/* A NaN or absurd firmware estimate gives a finite command. */
static void hostile_state(void) {
  controllerOutOfTreeInit();
  setpoint_t sp = {0};
  sp.mode.x = sp.mode.y = sp.mode.z = sp.mode.yaw = modeAbs;
  sp.position.z = 1.0f;
  sensorData_t sensors = {0};
  const float bad[3] = {NAN, 3e38f, -INFINITY};
  for (int k = 0; k < 3; k++) {
    state_t state = {0};
    state.position.x = bad[k];
    state.attitude.pitch = bad[k];
    sensors.gyro.z = bad[k];
    control_t c;
    controllerOutOfTree(&c, &sp, &sensors, &state, (stabilizerStep_t)(10 * k));
    CHECK(isfinite(c.thrustSi) && isfinite(c.torqueX) && isfinite(c.torqueY) &&
              isfinite(c.torqueZ),
          "state %g: command %g %g %g %g", bad[k], c.thrustSi, c.torqueX, c.torqueY,
          c.torqueZ);
  }
}

static void refusals(void) {
  static HsmcCfMemory never_created; /* zeroed */
  HsmcCfState s = {0};
  HsmcCfReference r = {0};
  HsmcCfCommand c = {.thrust = 7.0f};
  CHECK(!hsmc_cf_control(&never_created, &s, &r, 0.01f, &c), "uncreated memory stepped");
  CHECK(!hsmc_cf_control(NULL, &s, &r, 0.01f, &c), "null memory stepped");
  CHECK(!hsmc_cf_create(NULL), "null memory created");
  CHECK(c.thrust == 7.0f, "a refused step wrote its command");
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: glue_test FLIGHT.csv\n");
    return 2;
  }
  refusals();
  hostile_state();
  setpoint_modes();
  fly_the_recorded_flight(argv[1]);
  if (failures) {
    fprintf(stderr, "glue_test: %d failures\n", failures);
    return 1;
  }
  return 0;
}
