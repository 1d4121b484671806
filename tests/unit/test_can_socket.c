/* test_can_socket.c - error-frame decoding (pure) and argument checks that need no bus. */
#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "canbus/can_socket.h"

static can_msg errframe(uint32_t cls, const uint8_t d[8])
{
    can_msg m;
    memset(&m, 0, sizeof m);
    m.flags = CAN_MSG_ERR;
    m.id = cls;
    m.len = 8;
    memcpy(m.data, d, 8);
    return m;
}

static void test_states(void **state)
{
    (void)state;
    can_socket_error_info e;
    const uint8_t z[8] = {0};
    can_msg m = errframe(CAN_ERR_BUSOFF, z);
    assert_int_equal(can_socket_error_decode(&m, &e), 0);
    assert_int_equal(e.state, CAN_SOCKET_STATE_BUS_OFF);
    assert_true(e.bus_off);
    assert_string_equal(can_socket_bus_state_name(e.state), "bus-off");
    const uint8_t pas[8] = {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 135, 12};
    m = errframe(CAN_ERR_CRTL | CAN_ERR_CNT, pas);
    assert_int_equal(can_socket_error_decode(&m, &e), 0);
    assert_int_equal(e.state, CAN_SOCKET_STATE_PASSIVE);
    assert_true(e.tx_passive);
    assert_false(e.rx_passive);
    assert_true(e.have_counters);
    assert_int_equal(e.tx_errors, 135);
    assert_int_equal(e.rx_errors, 12);
    const uint8_t warn[8] = {0, CAN_ERR_CRTL_RX_WARNING, 0, 0, 0, 0, 0, 0};
    m = errframe(CAN_ERR_CRTL, warn);
    assert_int_equal(can_socket_error_decode(&m, &e), 0);
    assert_int_equal(e.state, CAN_SOCKET_STATE_WARNING);
    assert_true(e.rx_warning);
    assert_false(e.have_counters);
    const uint8_t act[8] = {0, CAN_ERR_CRTL_ACTIVE, 0, 0, 0, 0, 0, 0};
    m = errframe(CAN_ERR_CRTL, act);
    assert_int_equal(can_socket_error_decode(&m, &e), 0);
    assert_int_equal(e.state, CAN_SOCKET_STATE_ACTIVE);
    const uint8_t cnt[8] = {0, 0, 0, 0, 0, 0, 100, 3};
    m = errframe(CAN_ERR_CNT, cnt); /* state from the counters alone */
    assert_int_equal(can_socket_error_decode(&m, &e), 0);
    assert_int_equal(e.state, CAN_SOCKET_STATE_WARNING);
}

static void test_details(void **state)
{
    (void)state;
    can_socket_error_info e;
    const uint8_t d[8] = {5, 0, CAN_ERR_PROT_STUFF | CAN_ERR_PROT_TX, CAN_ERR_PROT_LOC_ACK, 0, 0, 0, 0};
    can_msg m = errframe(CAN_ERR_LOSTARB | CAN_ERR_PROT | CAN_ERR_ACK, d);
    assert_int_equal(can_socket_error_decode(&m, &e), 0);
    assert_true(e.lost_arbitration);
    assert_int_equal(e.lost_arbitration_bit, 5);
    assert_true(e.protocol_violation);
    assert_int_equal(e.protocol_type, CAN_ERR_PROT_STUFF | CAN_ERR_PROT_TX);
    assert_int_equal(e.protocol_location, CAN_ERR_PROT_LOC_ACK);
    assert_true(e.no_ack);
    assert_int_equal(e.state, CAN_SOCKET_STATE_UNKNOWN);
    m.flags = 0; /* a data frame is not an error frame */
    assert_int_equal(can_socket_error_decode(&m, &e), -EINVAL);
    m.flags = CAN_MSG_ERR;
    m.len = 4;
    assert_int_equal(can_socket_error_decode(&m, &e), -EINVAL);
}

static void test_open_arguments(void **state)
{
    (void)state;
    can_socket s;
    assert_int_equal(can_socket_open(&s, "this-name-is-too-long", NULL), -EINVAL);
    assert_int_equal(can_socket_open(&s, "", NULL), -EINVAL);
    assert_int_equal(can_socket_open(&s, "nosuchcan9", NULL), -ENODEV);
    can_socket_opts o = can_socket_default_opts();
    o.set_filters = true;
    o.n_filters = CAN_SOCKET_MAX_FILTERS + 1u;
    can_filter_rule r = {0, 0};
    o.filters = &r;
    assert_int_equal(can_socket_open(&s, "lo", &o), -EINVAL);
    can_socket_close(NULL);
}

static void test_closed_socket(void **state)
{
    (void)state;
    can_socket s = {.fd = -1};
    can_msg m;
    memset(&m, 0, sizeof m);
    assert_int_equal(can_socket_fd(&s), -EBADF);
    assert_int_equal(can_socket_fd(NULL), -EBADF);
    assert_int_equal(can_socket_send(&s, &m, 0), -EINVAL);
    assert_int_equal(can_socket_recv(&s, &m, NULL, 0), -EINVAL);
    can_socket_close(&s);
    assert_int_equal(s.fd, -1);
}

static void test_state_names(void **state)
{
    (void)state;
    assert_string_equal(can_socket_bus_state_name(CAN_SOCKET_STATE_UNKNOWN), "unknown");
    assert_string_equal(can_socket_bus_state_name(CAN_SOCKET_STATE_ACTIVE), "error-active");
    assert_string_equal(can_socket_bus_state_name(CAN_SOCKET_STATE_WARNING), "error-warning");
    assert_string_equal(can_socket_bus_state_name(CAN_SOCKET_STATE_PASSIVE), "error-passive");
    assert_string_equal(can_socket_bus_state_name(CAN_SOCKET_STATE_BUS_OFF), "bus-off");
    assert_string_equal(can_socket_bus_state_name((can_socket_bus_state)42), "unknown");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_states),
        cmocka_unit_test(test_details),
        cmocka_unit_test(test_open_arguments),
        cmocka_unit_test(test_closed_socket),
        cmocka_unit_test(test_state_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
