/*
 * units.h - the physical constants and unit conversions every module shares (prefix units_).
 *
 * One definition each, so that no file carries its own digits of pi. The conversions keep
 * the arithmetic of the code they replaced, operation for operation: rad/s -> rpm is
 * w * 30 / pi and rpm -> rad/s is rpm * pi / 30 (the plant, the loop, the configuration);
 * UNITS_RPM_PER_RAD_S is the multiplier form 60 / (2 pi) that the firmware uses. The two
 * forms can differ in the last bit, and the golden traces (tests/data/golden) hold each
 * site to the one it had.
 *
 * Header only and free of libc, so that the freestanding firmware core can include it.
 */
#ifndef DRILLHIL_UNITS_H
#define DRILLHIL_UNITS_H

#define UNITS_PI 3.14159265358979323846
#define UNITS_TWO_PI (2.0 * UNITS_PI)

/** rpm per rad/s as the firmware multiplies: 60 / (2 pi). */
#define UNITS_RPM_PER_RAD_S (60.0 / (2.0 * UNITS_PI))

/** rad/s -> rpm: w * 30 / pi. */
static inline double units_rpm(double omega_rad_s)
{
    return omega_rad_s * 30.0 / UNITS_PI;
}

/** rpm -> rad/s: rpm * pi / 30. */
static inline double units_rad_s(double rpm)
{
    return rpm * UNITS_PI / 30.0;
}

/** m/s -> m/h, the unit of ROP in every output (BIT_ROP, CSV columns, reports). */
static inline double units_m_h(double v_m_s)
{
    return v_m_s * 3600.0;
}

#endif
