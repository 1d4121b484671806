/*
 * wells.h - the drill strings of the presets, written once (prefix well_).
 *
 * The emulator's field presets (config/preset.h: field-2dof, and Well B for field-lumped and
 * field-wave) and drive-fw's tuning presets (--string 5in-dp | field-2dof | well-b,
 * docs/firmware.md "Tuning from pipe data") both read these rows, so the plant that is emulated
 * and the string the firmware is tuned for cannot drift apart. Sources in docs/model.md.
 *
 * A row is either tubular (pipe and, when bha.length_m > 0, a collar section, with G and rho)
 * or lumped (the 2-DOF model: a spring k between the top and a BHA inertia j_bha). Values are
 * in SI units; 0 means "not part of this row". Pure data: no function here computes physics,
 * each user derives what it needs (drive-fw: the BHA inertia rho I_p L + j_bit).
 */
#ifndef DRILLHIL_WELLS_H
#define DRILLHIL_WELLS_H

/* One uniform tubular section; the effective values, when given (> 0), replace what od/id
 * give (published models average a BHA of several tools into one section this way). */
typedef struct well_tube {
    double od_m;
    double id_m;
    double length_m;
    double polar_moment_m4;       /* effective polar moment of area */
    double area_m2;               /* effective steel area */
    double contact_radius_m;      /* effective friction arm */
    double g_pa;                  /* shear modulus of this section (0: the row's) */
    double damping_nms_per_rad_m; /* distributed damping of this section */
} well_tube;

/* The well around a string: survey and the wall's friction along the string. */
typedef struct well_hole {
    const char *survey;           /* MD:INC:AZI inline list (m, degrees), as well.survey */
    double mud_density_kg_m3;     /* 0 = in air */
    double mu_static, mu_kinetic; /* string friction: static and kinetic levels */
    double stiction_speed_rad_s;
} well_hole;

typedef struct well_data {
    double g_pa;                                 /* shear modulus of the string */
    double rho_kg_m3;                            /* density of the string */
    well_tube pipe;                              /* drill pipe; length 0 for a lumped row */
    well_tube bha;                               /* collars; length 0 = none (bha_inertia_kgm2 is then given) */
    double bha_inertia_kgm2;                     /* given lumped BHA inertia (tubular rows without collars) */
    double j_top_kgm2;                           /* top drive (rotary table in the 2-DOF set) */
    double j_bit_kgm2;                           /* bit inertia lumped below the collars */
    double k_nm_per_rad;                         /* lumped: string stiffness */
    double c_nms_per_rad;                        /* lumped: string damping */
    double j_bha_kgm2;                           /* lumped: BHA inertia at the end of the spring */
    double c_top_nms_per_rad, c_bit_nms_per_rad; /* viscous damping at the ends */
    double damping_nms_per_rad_m;                /* distributed damping per metre */
    well_hole hole;                              /* survey.survey NULL: no well around the string */
} well_data;

/* The rows. */
extern const well_data well_5in_dp;      /* 5" drill pipe, 2000 m, 259 kg.m^2 BHA (drive-fw only) */
extern const well_data well_field_2dof;  /* Navarro-Lopez field set, lumped 2-DOF */
extern const well_data well_b;           /* Aarsnes & Shor Well B: 2270 m pipe, 230 m collars */
extern const well_data well_b_published; /* Well B as their published code defines it, with its survey */

#endif
