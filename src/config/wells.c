/*
 * wells.c - see wells.h. Well B is "parameters_WellB.m" of Aarsnes & Shor as the emulator models
 * it (pipe 146.5 x 123.0 mm, collars 203.2 x 71.4 mm, 2500 m measured depth of which 230 m BHA;
 * the bit inertia is an assumption); the 2-DOF set is Navarro-Lopez's field case; the 5" pipe is
 * the NORCE example of docs/firmware.md.
 */
#include "config/wells.h"

const well_data well_5in_dp = {
    .g_pa = 79.3e9,
    .rho_kg_m3 = 7850.0,
    .pipe = {.od_m = 0.127, .id_m = 0.1086, .length_m = 2000.0},
    .bha_inertia_kgm2 = 259.0,
    .j_top_kgm2 = 2900.0,
};

const well_data well_field_2dof = {
    .j_top_kgm2 = 2122.0,
    .k_nm_per_rad = 861.5336,
    .c_nms_per_rad = 172.3067,
    .j_bha_kgm2 = 471.9698,
    .c_top_nms_per_rad = 425.0,
    .c_bit_nms_per_rad = 50.0,
};

const well_data well_b = {
    .g_pa = 61e9,
    .rho_kg_m3 = 7850.0,
    .pipe = {.od_m = 0.1465, .id_m = 0.123, .length_m = 2270.0},
    .bha = {.od_m = 0.2032, .id_m = 0.0714, .length_m = 230.0},
    .j_top_kgm2 = 2900.0,
    .j_bit_kgm2 = 20.0,
    .damping_nms_per_rad_m = 0.01,
};

/* Aarsnes & Shor's parameters_WellB.m at MD 2500 m with MAIN.m's friction (mu 0.3, fRat 0.65,
 * oThres 1.5 rad/s): the pipe's radii, the BHA's length-weighted averages (polar moment with the
 * code's own extra factor pi, area, outer radius) over 230 m, G 61 / 67 GPa, the weight in air.
 * Damping: their kt = 50 at their 12 internal steps per 10 ms is a speed decay of
 * 2 kt dt = 0.0833 1/s, i.e. 0.0833 rho I_p per metre of each section. */
const well_data well_b_published = {
    .g_pa = 61e9,
    .rho_kg_m3 = 7850.0,
    .pipe = {.od_m = 0.146529, .id_m = 0.123024, .length_m = 2270.0, .damping_nms_per_rad_m = 0.014895},
    .bha = {.length_m = 230.0,
            .polar_moment_m4 = 4.7067e-4,
            .area_m2 = 0.022866,
            .contact_radius_m = 0.09713,
            .g_pa = 67e9,
            .damping_nms_per_rad_m = 0.30790},
    .j_top_kgm2 = 2900.0,
    .j_bit_kgm2 = 0.001,
    .hole = {.survey = "0:0:0, 500:0:0, 1600:60:0, 4000:60:0",
             .mu_static = 0.3,
             .mu_kinetic = 0.195,
             .stiction_speed_rad_s = 1.5},
};
