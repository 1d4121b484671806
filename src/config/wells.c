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
