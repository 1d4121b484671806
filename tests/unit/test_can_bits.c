/* test_can_bits.c - worst-case frame bit lengths against the formulas of can_bits.h, by hand. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "canbus/can_bits.h"

static uint32_t nominal(uint8_t flags, uint8_t len)
{
    can_msg m = {.id = 0x123, .len = len, .flags = flags};
    can_bits b;
    assert_int_equal(can_bits_frame(&m, &b), 0);
    return b.nominal;
}

static void test_classic(void **state)
{
    (void)state;
    /* 34 + 64 + 13 + floor(97 / 4) = 135; 54 + 64 + 13 + floor(117 / 4) = 160 (Davis et al. 2007) */
    assert_int_equal(nominal(0, 8), 135);
    assert_int_equal(nominal(CAN_MSG_EXT, 8), 160);
    /* 0 bytes: 34 + 13 + floor(33 / 4) = 55; 54 + 13 + 13 = 80 */
    assert_int_equal(nominal(0, 0), 55);
    assert_int_equal(nominal(CAN_MSG_EXT, 0), 80);
    /* a remote request carries no data whatever its DLC */
    assert_int_equal(nominal(CAN_MSG_RTR, 8), 55);
    /* 3 bytes extended: 54 + 24 + 13 + floor(77 / 4) = 110 */
    assert_int_equal(nominal(CAN_MSG_EXT, 3), 110);
    can_msg bad = {.len = 9};
    can_bits b;
    assert_int_equal(can_bits_frame(&bad, &b), -EINVAL);
    assert_int_equal(can_bits_frame(NULL, &b), -EINVAL);
}

static void test_fd_and_error(void **state)
{
    (void)state;
    can_bits b;
    /* 64 bytes, 11-bit ID, BRS: arbitration 17 + 13 nominal; data 5 + 512 + floor(533 / 4) + 21 + 4 + 7 */
    can_msg m = {.id = 0x123, .len = 64, .flags = CAN_MSG_FD | CAN_MSG_BRS};
    assert_int_equal(can_bits_frame(&m, &b), 0);
    assert_int_equal(b.nominal, 30);
    assert_int_equal(b.data, 5 + 512 + 133 + 32);
    /* 8 bytes without BRS: all nominal, 17 + 69 + floor(85 / 4) + 27 + 13 */
    m.len = 8;
    m.flags = CAN_MSG_FD;
    assert_int_equal(can_bits_frame(&m, &b), 0);
    assert_int_equal(b.nominal, 17 + 69 + 21 + 27 + 13);
    assert_int_equal(b.data, 0);
    m.len = 13;
    assert_int_equal(can_bits_frame(&m, &b), -EINVAL);
    can_msg e = {.id = 0x40, .len = 8, .flags = CAN_MSG_ERR};
    assert_int_equal(can_bits_frame(&e, &b), 0);
    assert_int_equal(b.nominal + b.data, 0);
}

static void test_time(void **state)
{
    (void)state;
    can_bits b = {.nominal = 135, .data = 0};
    assert_int_equal(can_bits_time_ns(b, 500000, 500000), 270000);
    b = (can_bits){.nominal = 30, .data = 682};
    /* 30 / 500 kbit/s = 60 us, 682 / 2 Mbit/s = 341 us */
    assert_int_equal(can_bits_time_ns(b, 500000, 2000000), 401000);
    b = (can_bits){.nominal = 1, .data = 0};
    assert_int_equal(can_bits_time_ns(b, 3, 3), 333333334); /* rounded up */
    assert_int_equal(can_bits_time_ns(b, 0, 3), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_classic),
        cmocka_unit_test(test_fd_and_error),
        cmocka_unit_test(test_time),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
