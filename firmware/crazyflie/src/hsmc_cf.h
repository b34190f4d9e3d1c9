/* The flight loop of hsmc's Crazyflie controller (rust/: a no_std static
 * library for thumbv7em-none-eabihf): the paper EKF and AHSMC in f32, in
 * memory the caller gives, one call per 10 ms period, SI units. World x, y,
 * z up; body x forward, y left, z up. */
#ifndef HSMC_CF_H
#define HSMC_CF_H

#include <stdbool.h>
#include <stdint.h>

/* The flight loop's state fits in this many bytes (rust/src/lib.rs checks). */
#define HSMC_CF_MEMORY_BYTES 4096

typedef struct {
  _Alignas(8) uint8_t bytes[HSMC_CF_MEMORY_BYTES];
} HsmcCfMemory;

typedef struct {
  float position[3];  /* m */
  float velocity[3];  /* m/s */
  float euler[3];     /* ZYX roll, pitch, yaw (rad) */
  float body_rate[3]; /* the gyro's p, q, r (rad/s) */
} HsmcCfState;

typedef struct {
  float position[3];     /* m */
  float velocity[3];     /* m/s */
  float acceleration[3]; /* m/s^2 */
  float yaw;             /* rad */
  float yaw_rate;        /* rad/s */
} HsmcCfReference;

typedef struct {
  float thrust;    /* N */
  float torque[3]; /* N m, about body x, y, z */
} HsmcCfCommand;

/* Creates the flight loop in `memory`; false if it is NULL. */
bool hsmc_cf_create(HsmcCfMemory *memory);

/* One period of `dt` seconds; false (and `command` untouched) if a pointer
 * is NULL or `memory` holds no flight loop. */
bool hsmc_cf_control(HsmcCfMemory *memory, const HsmcCfState *state,
                     const HsmcCfReference *reference, float dt,
                     HsmcCfCommand *command);

#endif
