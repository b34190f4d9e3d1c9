/* The firmware's units and conventions to hsmc's (hsmc_controller.c). */
#ifndef HSMC_GLUE_H
#define HSMC_GLUE_H

#include "hsmc_cf.h"
#include "stabilizer_types.h"

/* The stabilizer's 1 kHz loop runs hsmc's flight loop at this rate. */
#define HSMC_RATE_HZ RATE_100_HZ

/* The state hsmc flies on: the firmware's estimate (position, velocity,
 * attitude in degrees with the legacy pitch sign) and gyro (deg/s). */
void hsmcStateOf(const state_t *state, const sensorData_t *sensors,
                 HsmcCfState *out);

/* Whether hsmc flies the setpoint: x, y and z each given as a position or
 * a velocity. Attitude, rate and idle setpoints go to the firmware's PID. */
bool hsmcFliesSetpoint(const setpoint_t *setpoint);

/* The reference of a setpoint hsmc flies: a position axis its position,
 * velocity and acceleration; a velocity axis its velocity, from where the
 * vehicle is (world frame; a body-frame velocity is turned by the yaw);
 * the yaw absolute or as a rate from the current yaw. */
void hsmcReferenceOf(const setpoint_t *setpoint, const HsmcCfState *now,
                     HsmcCfReference *out);

#endif
