/* frictionlab's servo as a MuJoCo actuator plugin ("frictionlab.servo"), through the C ABI.
 *
 * Each step MuJoCo asks the plugin for its actuator's force; the plugin asks frictionlab's core
 * (fl_servo_torques: the firmware's duty, the motor's torque, the friction budget clipped against
 * the torque that would stop the joint within the step) with the joint's angle and speed, MuJoCo's
 * own passive, bias (gravity) and applied torques as the external torque, its mass matrix's diagonal
 * (the joint's inertia with what it carries: the stopping torque of a joint coupled to others is
 * approximate) as the inertia and its time step. The force it writes is the motor's torque plus the friction.
 *
 *   <extension><plugin plugin="frictionlab.servo"><instance name="servo">
 *     <config key="kt" value="..."/> ... every one of the 15 parameters (fl_servo_parameter_name),
 *     <config key="error_gain" value="..."/> <config key="max_duty" value="1"/>
 *     <config key="max_current" value="1.75"/>   (optional: no limit)
 *     <config key="kp" value="400"/> <config key="vin" value="7.4"/>
 *   </instance></plugin></extension>
 *   <actuator><plugin joint="servo" plugin="frictionlab.servo" instance="servo"/></actuator>
 *
 * The actuator's control (data.ctrl) is the goal angle (rad); the instance's three plugin states are
 * the firmware's gain, the supply voltage and the torque enable (1 or 0), set from kp and vin (and 1) at
 * a reset and writable at any step (data.plugin_state): one instance per servo (an instance's actuators
 * share them). The joint must be a hinge or a slide, the actuator's gear 1 (the servo's torques are at
 * its output): checked when the model's data is made. frictionlab.actuators.mujoco.bench_xml
 * (plugin=True) writes BAM's bench this way.
 *
 * Build (Linux; the MuJoCo wheel ships its headers and library; frictionlab's static library from
 * `cargo build -p frictionlab-ffi --release`):
 *   cc -shared -fPIC -O2 -I $MUJOCO/include -I crates/frictionlab-ffi/include examples/mujoco/servo_plugin.c \
 *      target/release/libfrictionlab_ffi.a -L $MUJOCO -l:libmujoco.so.4.2.0 -Wl,-rpath,$MUJOCO \
 *      -lm -lpthread -ldl -o libfrictionlab_servo.so
 * and load it with mujoco.mj_loadPluginLibrary before compiling the model (docs/actuators.md).
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "frictionlab.h"

#define N_EXTRA 5
static const char* EXTRA[N_EXTRA] = {"error_gain", "max_duty", "max_current", "kp", "vin"};
static const char* ATTRIBUTES[FL_SERVO_PARAMETERS + N_EXTRA];

enum { STATE_KP, STATE_VIN, STATE_ENABLE, N_STATE };

/* A message to standard error (unbuffered: what a process that compiles the model sees at once) and to
 * MuJoCo's warning handler. */
static void say(const char* format, ...) {
  char text[512];
  va_list args;
  va_start(args, format);
  vsnprintf(text, sizeof text, format, args);
  va_end(args);
  fprintf(stderr, "frictionlab.servo: %s\n", text);
  mju_warning("frictionlab.servo: %s", text);
}

/* A config value as a finite double, or NAN when it is missing or not a number. */
static double config_number(const mjModel* m, int instance, const char* key) {
  const char* s = mj_getPluginConfig(m, instance, key);
  if (!s || !*s) return NAN;
  char* end = NULL;
  double v = strtod(s, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  return (end && *end == '\0' && isfinite(v)) ? v : NAN;
}

static int servo_nstate(const mjModel* m, int instance) {
  (void)m;
  (void)instance;
  return N_STATE;
}

static void servo_reset(const mjModel* m, mjtNum* state, void* data, int instance) {
  (void)data;
  state[STATE_KP] = config_number(m, instance, "kp");
  state[STATE_VIN] = config_number(m, instance, "vin");
  state[STATE_ENABLE] = 1.0;
}

static int servo_init(const mjModel* m, mjData* d, int instance) {
  double values[FL_SERVO_PARAMETERS];
  for (size_t i = 0; i < FL_SERVO_PARAMETERS; i++) {
    values[i] = config_number(m, instance, fl_servo_parameter_name(i));
    if (isnan(values[i])) {
      say("config %s is missing or not a finite number", fl_servo_parameter_name(i));
      return -1;
    }
  }
  double gain = config_number(m, instance, "error_gain"), duty = config_number(m, instance, "max_duty");
  const char* current_s = mj_getPluginConfig(m, instance, "max_current");
  double current = (current_s && *current_s) ? config_number(m, instance, "max_current") : INFINITY;
  double kp = config_number(m, instance, "kp"), vin = config_number(m, instance, "vin");
  if (isnan(gain) || isnan(duty) || isnan(current) || isnan(kp) || isnan(vin)) {
    say("error_gain, max_duty, kp and vin must be finite numbers (max_current too, if given)");
    return -1;
  }
  FlServoFirmware firmware = {gain, duty, current};
  for (int i = 0; i < m->nu; i++) {
    if (m->actuator_plugin[i] != instance) continue;
    int joint = m->actuator_trnid[2 * i];
    if (m->actuator_trntype[i] != mjTRN_JOINT ||
        (m->jnt_type[joint] != mjJNT_HINGE && m->jnt_type[joint] != mjJNT_SLIDE)) {
      say("actuator %d drives no hinge or slide joint (the servo's output is one joint)", i);
      return -1;
    }
    if (m->actuator_gear[6 * i] != 1) {
      say("actuator %d has gear %g; the servo's torques are at its output (gear 1)", i, m->actuator_gear[6 * i]);
      return -1;
    }
  }
  size_t size = (fl_servo_size() + 15) / 16 * 16;
  void* mem = aligned_alloc(16, size);
  if (!mem) return -1;
  int status = fl_servo_init(mem, size, values, FL_SERVO_PARAMETERS, &firmware);
  if (status != FL_STATUS_OK) {
    free(mem);
    int bad = fl_servo_first_invalid(values, FL_SERVO_PARAMETERS, &firmware);
    if (bad >= 0 && bad < (int)FL_SERVO_PARAMETERS) {
      say("config %s = %g is out of its range", fl_servo_parameter_name(bad), values[bad]);
    } else if (bad >= (int)FL_SERVO_PARAMETERS) {
      double firmware[3] = {gain, duty, current};
      say("config %s = %g is out of its range", EXTRA[bad - FL_SERVO_PARAMETERS],
                  firmware[bad - FL_SERVO_PARAMETERS]);
    } else {
      say("the parameters were refused (status %d)", status);
    }
    return -1;
  }
  d->plugin_data[instance] = (uintptr_t)mem;
  return 0;
}

static void servo_destroy(mjData* d, int instance) {
  free((void*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static void servo_copy(mjData* dest, const mjModel* m, const mjData* src, int instance) {
  (void)m;
  size_t size = (fl_servo_size() + 15) / 16 * 16;
  void* mem = aligned_alloc(16, size);
  if (mem) memcpy(mem, (const void*)src->plugin_data[instance], size);
  dest->plugin_data[instance] = (uintptr_t)mem;
}

static void servo_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  (void)capability_bit;
  const void* servo = (const void*)d->plugin_data[instance];
  const mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  for (int i = 0; i < m->nu; i++) {
    if (m->actuator_plugin[i] != instance) continue;
    int joint = m->actuator_trnid[2 * i]; /* a hinge or a slide with gear 1: checked at init */
    int dof = m->jnt_dofadr[joint];
    FlServoInput input = {d->ctrl[i], state[STATE_KP], state[STATE_VIN], state[STATE_ENABLE] != 0.0};
    mjtNum external = d->qfrc_applied[dof] + d->qfrc_passive[dof] - d->qfrc_bias[dof];
    /* the joint's diagonal of the mass matrix (MuJoCo 4's lower-triangular CSR: a row's diagonal last) */
    mjtNum inertia = d->M[m->M_rowadr[dof] + m->M_rownnz[dof] - 1];
    FlServoTorques out;
    int status = fl_servo_torques(servo, d->qpos[m->jnt_qposadr[joint]], d->qvel[dof], &input, external, inertia,
                                  m->opt.timestep, &out);
    if (status == FL_STATUS_OK) {
      d->actuator_force[i] = out.motor_nm + out.friction_nm;
    } else {
      say("fl_servo_torques refused the step at t = %g (status %d)", d->time, status);
    }
  }
}

mjPLUGIN_LIB_INIT(frictionlab_servo) {
  for (size_t i = 0; i < FL_SERVO_PARAMETERS; i++) ATTRIBUTES[i] = fl_servo_parameter_name(i);
  for (int i = 0; i < N_EXTRA; i++) ATTRIBUTES[FL_SERVO_PARAMETERS + i] = EXTRA[i];
  mjpPlugin plugin;
  mjp_defaultPlugin(&plugin);
  plugin.name = "frictionlab.servo";
  plugin.capabilityflags |= mjPLUGIN_ACTUATOR;
  plugin.nattribute = FL_SERVO_PARAMETERS + N_EXTRA;
  plugin.attributes = ATTRIBUTES;
  plugin.nstate = servo_nstate;
  plugin.init = servo_init;
  plugin.destroy = servo_destroy;
  plugin.copy = servo_copy;
  plugin.reset = servo_reset;
  plugin.compute = servo_compute;
  mjp_registerPlugin(&plugin);
}
