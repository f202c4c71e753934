/* munsat capillary library: liquid-bridge forces and Eq. 4 tensors from a munsat-tablegen table.
 *
 * A table is opened for one scene slice (surface tension, contact angle, capillary pressure u_c,
 * radius range); a bridge is the curve of one sphere pair (radii R_a, R_b) at that u_c; it gives
 * the force at a gap, the rupture distance and the Eq. 4 tensors. SI units throughout: m, N, Pa,
 * N/m, m^3; angles in degrees. Gap conventions: gap >= rupture distance: no bridge (the values at
 * rupture are returned; check munsat_bridge_rupture_distance first); gap < 0 (overlap): the
 * bridge at contact; a curve ending above contact: the bridge at its smallest stable gap.
 *
 * Every function returns a munsat_status; on an error the message of the calling thread's last
 * error is munsat_last_error() (it names the key, the value and the allowed range). No C++
 * exception crosses this interface. A bridge stays valid after its table is closed or its u_c
 * changed (it keeps its own curve); a table or bridge may be used by one thread at a time,
 * different bridges from different threads.
 */
#ifndef MUNSAT_CAPILLARY_H
#define MUNSAT_CAPILLARY_H

#define MUNSAT_CAPILLARY_API_VERSION 1

#include <math.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum munsat_status {
  MUNSAT_OK = 0,
  MUNSAT_ERROR_ARGUMENT = 1, /* a null pointer, NaN or out-of-range value */
  MUNSAT_ERROR_FILE = 2,     /* the table cannot be read or is not a munsat table */
  MUNSAT_ERROR_RANGE = 3,    /* the scene needs u*, r or theta outside the table */
  MUNSAT_ERROR_MEMORY = 4,
  MUNSAT_ERROR_INTERNAL = 5
} munsat_status;

typedef enum munsat_method { MUNSAT_CUBIC = 0, MUNSAT_LINEAR = 1 } munsat_method;

typedef struct munsat_scene {
  double surface_tension;      /* gamma, N/m, > 0 */
  double contact_angle_deg;    /* theta, within the table's range */
  double capillary_pressure;   /* u_c, Pa, > 0 */
  double radius_min, radius_max; /* m, 0 < min <= max */
  munsat_method method;
} munsat_scene;

/* One bridge at one gap (Eq. 4 tensors a e(x)e + b (delta - e(x)e) about the bridge axis e). */
typedef struct munsat_bridge_state {
  double force;              /* N, attractive > 0 */
  double volume;             /* m^3 */
  double rupture_distance;   /* m */
  double delta1_deg, delta2_deg; /* filling angles on the smaller / larger sphere */
  double mu_Vw[2];           /* m^3 (axial, transverse) */
  double mu_Ssw[2];          /* m^3 */
  double mu_Saw[2];          /* m^2 */
  double mu_Gamma[2];        /* m^2 */
} munsat_bridge_state;

typedef struct munsat_table munsat_table;
typedef struct munsat_bridge munsat_bridge;

/* A bridge's force curve, for evaluation in the caller's own hot loop by munsat_curve_force
 * (inline below: the same operations as munsat_bridge_force, so bitwise the same value). Valid
 * while its bridge is open. segments: per segment of the curve in s = sqrt((d_rupt - D)/(d_rupt -
 * d_min)), 8 doubles: the cubic coefficients c0..c3 of F* and then of V* in the local t in [0, 1). */
typedef struct munsat_curve {
  const double* segments;
  double rupture_gap_star;   /* d_rupt / R2 */
  double inv_range;          /* R2 / (d_rupt - d_min) */
  double x_max;              /* largest s^2 used */
  double n_seg;              /* number of segments, as a double */
  int last_seg;              /* n_seg - 1 */
  double inv_r2;             /* 1 / R2 (1/m) */
  double force_scale;        /* 2 pi gamma R2 (N) */
  double rupture_distance;   /* d_rupt (m) */
} munsat_curve;

int munsat_api_version(void);   /* MUNSAT_CAPILLARY_API_VERSION of the library */
const char* munsat_version(void);
const char* munsat_last_error(void);
const char* munsat_status_name(munsat_status status);

munsat_status munsat_table_open(const char* path, const munsat_scene* scene, munsat_table** table);
/* New u_c: later bridges use it; bridges already made keep theirs. */
munsat_status munsat_table_set_capillary_pressure(munsat_table* table, double capillary_pressure);
/* Largest rupture distance (m) of the pairs with radii in the scene's range (a neighbour cutoff):
 * the largest d_rupt on a 9 x 9 grid of the radius range, plus 1 %. */
munsat_status munsat_table_max_rupture_distance(const munsat_table* table, double* distance);
void munsat_table_close(munsat_table* table);

munsat_status munsat_bridge_open(const munsat_table* table, double radius_a, double radius_b,
                                 munsat_bridge** bridge);
munsat_status munsat_bridge_rupture_distance(const munsat_bridge* bridge, double* distance);
munsat_status munsat_bridge_force(const munsat_bridge* bridge, double gap, double* force);
munsat_status munsat_bridge_force_volume(const munsat_bridge* bridge, double gap, double* force, double* volume);
munsat_status munsat_bridge_properties(const munsat_bridge* bridge, double gap, munsat_bridge_state* state);
munsat_status munsat_bridge_curve(const munsat_bridge* bridge, munsat_curve* curve);
void munsat_bridge_close(munsat_bridge* bridge);

/* F (N) at the gap D (m), D < d_rupt (gap conventions above); no argument checks. */
static inline double munsat_curve_force(const munsat_curve* c, double gap) {
  double x = (c->rupture_gap_star - gap * c->inv_r2) * c->inv_range;
  x = x < 0.0 ? 0.0 : (x > c->x_max ? c->x_max : x);
  const double u = sqrt(x) * c->n_seg;
  int seg = (int)u;
  seg = seg > c->last_seg ? c->last_seg : seg;
  const double t = u - seg;
  const double* k = c->segments + 8 * seg;
  return c->force_scale * (k[0] + t * (k[1] + t * (k[2] + t * k[3])));
}

#ifdef __cplusplus
}
#endif
#endif
