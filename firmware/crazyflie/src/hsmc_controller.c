/* hsmc's controller as the Crazyflie's out-of-tree controller
 * (CONFIG_CONTROLLER_OOT): the paper EKF and AHSMC of hsmc-core in f32,
 * at 100 Hz, on the firmware's estimate, commanding force and torque.
 * Attitude, rate and idle setpoints (manual flight) go to the firmware's
 * PID controller, as the firmware's out-of-tree example flies them. */
#include <math.h>
#include <stdbool.h>

#include "controller.h"
#include "hsmc_cf.h"
#include "hsmc_glue.h"

/* The firmware's PID controller (controller_pid.h). */
void controllerPidInit(void);
void controllerPid(control_t *control, const setpoint_t *setpoint,
                   const sensorData_t *sensors, const state_t *state,
                   const stabilizerStep_t stabilizerStep);

#define HSMC_DEG (0.017453292519943295f) /* rad per degree */

/* Everything in statics: the stabilizer task's stack is small. */
static HsmcCfMemory memory;
static bool created;
static HsmcCfState now;
static HsmcCfReference reference;
static HsmcCfCommand command;

void hsmcStateOf(const state_t *state, const sensorData_t *sensors,
                 HsmcCfState *out) {
  out->position[0] = state->position.x;
  out->position[1] = state->position.y;
  out->position[2] = state->position.z;
  out->velocity[0] = state->velocity.x;
  out->velocity[1] = state->velocity.y;
  out->velocity[2] = state->velocity.z;
  /* state->attitude is the legacy CF2 frame, whose pitch is inverted. */
  out->euler[0] = state->attitude.roll * HSMC_DEG;
  out->euler[1] = -state->attitude.pitch * HSMC_DEG;
  out->euler[2] = state->attitude.yaw * HSMC_DEG;
  out->body_rate[0] = sensors->gyro.x * HSMC_DEG;
  out->body_rate[1] = sensors->gyro.y * HSMC_DEG;
  out->body_rate[2] = sensors->gyro.z * HSMC_DEG;
}

static bool flown(stab_mode_t m) { return m == modeAbs || m == modeVelocity; }

bool hsmcFliesSetpoint(const setpoint_t *setpoint) {
  const setpoint_mode_t *m = &setpoint->mode;
  return flown(m->x) && flown(m->y) && flown(m->z);
}

void hsmcReferenceOf(const setpoint_t *setpoint, const HsmcCfState *now,
                     HsmcCfReference *out) {
  const setpoint_mode_t *m = &setpoint->mode;
  const stab_mode_t axes[3] = {m->x, m->y, m->z};
  const float pos[3] = {setpoint->position.x, setpoint->position.y,
                        setpoint->position.z};
  float vel[3] = {setpoint->velocity.x, setpoint->velocity.y,
                  setpoint->velocity.z};
  const float acc[3] = {setpoint->acceleration.x, setpoint->acceleration.y,
                        setpoint->acceleration.z};
  if (setpoint->velocity_body) {
    const float c = cosf(now->euler[2]), s = sinf(now->euler[2]);
    const float vx = vel[0], vy = vel[1];
    vel[0] = c * vx - s * vy;
    vel[1] = s * vx + c * vy;
  }
  for (int i = 0; i < 3; i++) {
    if (axes[i] == modeAbs) {
      out->position[i] = pos[i];
      out->velocity[i] = vel[i];
      out->acceleration[i] = acc[i];
    } else {
      /* A velocity: no position error, no acceleration asked. */
      out->position[i] = now->position[i];
      out->velocity[i] = vel[i];
      out->acceleration[i] = 0.0f;
    }
  }
  if (m->yaw == modeVelocity) {
    out->yaw = now->euler[2];
    out->yaw_rate = setpoint->attitudeRate.yaw * HSMC_DEG;
  } else {
    out->yaw = setpoint->attitude.yaw * HSMC_DEG;
    out->yaw_rate = 0.0f;
  }
}

void controllerOutOfTreeInit(void) {
  created = hsmc_cf_create(&memory);
  command = (HsmcCfCommand){0};
  controllerPidInit();
}

bool controllerOutOfTreeTest(void) { return created; }

void controllerOutOfTree(control_t *control, const setpoint_t *setpoint,
                         const sensorData_t *sensors, const state_t *state,
                         const stabilizerStep_t stabilizerStep) {
  if (!hsmcFliesSetpoint(setpoint)) {
    controllerPid(control, setpoint, sensors, state, stabilizerStep);
    return;
  }
  if (RATE_DO_EXECUTE(HSMC_RATE_HZ, stabilizerStep)) {
    hsmcStateOf(state, sensors, &now);
    hsmcReferenceOf(setpoint, &now, &reference);
    if (!hsmc_cf_control(&memory, &now, &reference, 1.0f / HSMC_RATE_HZ,
                         &command)) {
      command = (HsmcCfCommand){0};
    }
  }
  /* Between hsmc's periods the last command is held. */
  control->controlMode = controlModeForceTorque;
  control->thrustSi = command.thrust;
  control->torqueX = command.torque[0];
  control->torqueY = command.torque[1];
  control->torqueZ = command.torque[2];
}
