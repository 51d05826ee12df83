"""SCIP 2.0 codec and parsers: golden replies of hardware.md §1.9/§1.10, and fuzzing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.hardware import scip
from app.hardware.errors import ProtocolError

FUZZ = settings(max_examples=200, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])

# hardware.md §1.10: a real UTM-30LX MD reply (kamiyan.hatenablog.jp, 2008), re-typed there.
REAL_CAPTURE = (
    b"MD0000108004100;741478125000\n99b\n03FnG\n"
    b"03E03U03U03O03K03N03L03L03P03N03O03O03P03P03U03U03V03Y03\\03b03d0E\n"
    b"3e03e03e03e04\\03o04A0Zm0[90[=0oY0\\P0\\O0\\P06006803A02g02m02X02^021\n"
    b"c0330340ad0b80bJ0bT0c60c=0cW0d:0`X0^W0\\;0[:0YF0X20VY0UD0TA0Rf0R=H\n"
    b"0Q00PA0ON0NR02j02j03303303303302i02k02c02`02`02\\02Z02\\02\\02Z02]01\n"
    b"2W02]02^02d02f02=02=0KR0IF0Hf0Gd0Fa0FU0ED0BR07E04F03;02d02a02_02H\n"
    b"_02]02]02^02_02Z02\\02V02W02`02`02_02_02a02h02g03608J0:70:h0;60;[:\n"
    b"0;h0<B0<O0<\\0=<0=o0>20>T0?80?I0>=0>20>W0?h0Ad0BO0AN0@h0@@0?V0?90[\n"
    b">a0>?0=\\0=P0<f0<M0<E0;i0;d0;d0<10<D0<G0<T0<b0=90=C0=S0=\\0=i0><0>K\n"
    b"E0>U0?10?90?V0?h0@D0@f0AC0A\\0B70Ba0CH0Cl0D[0EJ0EM0E=0E80E50Df0D]A\n"
    b"0DS0DN0Be0A_0Ac0Ae0An0AA0A70A70AE0AH0@S0@S0A20AM0A?0@d0@n0AJ0AO0N\n"
    b"A[0Ae0A]0A]0AH0AG0AC0A^0BS0BA0Ad0Ab0Bc0Bb0BG0An0B10B10BE0C]0CB0BG\n"
    b"o0Bi0CG0DX0Cg0D?0CT0CE0CL0F=0HJ0H[0L50LL0LW0M80MR0Mf0N20j40Uc0UL=\n"
    b"0Te0So0Pi0Pi0TN0NX0M60M90MS0MM0MJ0N>0MY0MB0M;X\n\n"
)


def test_encodings_of_the_spec() -> None:
    assert scip.encode(1234, 2) == b"CB"
    assert scip.encode(5432, 3) == b"1Dh"
    assert scip.encode(16_000_000, 4) == b"m2@0"
    assert scip.decode(b"m2@0") == 16_000_000
    assert scip.encode_values(np.array([1000, 5432, 1]), 3) == b"0?X1Dh001"
    np.testing.assert_array_equal(scip.decode_values(b"0?X1Dh001", 3), [1000, 5432, 1])


def test_lines_of_the_spec() -> None:
    assert scip.status_line("00") == b"00P\n"
    assert scip.status_line("99") == b"99b\n"
    assert scip.status_line("04") == b"04T\n"
    assert scip.status_line("10") == b"10Q\n"
    assert scip.info_line("ARES", "1440") == b"ARES:1440;^\n"
    assert scip.info_line("DMIN", "23") == b"DMIN:23;7\n"
    assert scip.info_line("MODL", "UTM-30LX") == b"MODL:UTM-30LX;@\n"
    assert scip.timestamp_line(5000) == b"01>8G\n"


def test_pp_block_of_the_spec_parses() -> None:
    body = [b"MODL:UTM-30LX;@", b"DMIN:23;7", b"DMAX:60000;J", b"ARES:1440;^", b"AMIN:0;?",
            b"AMAX:1080;Z", b"AFRT:540;0", b"SCAN:2400;U"]
    info = scip.parse_info(body)
    assert info["AFRT"] == "540" and info["SCAN"] == "2400" and info["DMAX"] == "60000"


def test_info_sum_with_the_semicolon_is_accepted_too() -> None:
    text = b"STAT:ok"
    with_semicolon = text + b";" + bytes([scip.checksum(text + b";")])
    assert scip.parse_info([with_semicolon]) == {"STAT": "ok"}


def test_info_value_may_end_in_a_semicolon_sum() -> None:
    # a sum char can be ';' itself: never split from the right
    for n in range(2000):
        value = "a" * (n % 64) + str(n)
        line = scip.info_line("K", value).rstrip(b"\n")
        if line.endswith(b";;"):
            assert scip.parse_info([line]) == {"K": value}
            break
    else:  # pragma: no cover
        pytest.fail("no value with a ';' sum found")


def test_gd_example_a() -> None:
    data = b"GD0540054201\n00P\n01>8G\n0?X1Dh001e\n\n"
    replies, rest = scip.split_replies(data)
    assert rest == b""
    req = scip.ScanRequest("GD", 540, 542, 1)
    stamp, values = scip.parse_scan(replies[0], req)
    assert stamp == 5000
    np.testing.assert_array_equal(values, [1000, 5432, 1])
    np.testing.assert_array_equal(scip.values_to_metres(values), np.float32([1.0, 5.432, 0.0]))


def test_md_example_b() -> None:
    data = (b"MD0540054200002\n00P\n\n"
            b"MD0540054200001\n99b\n01>Q`\n0O@0OA>YPV\n\n"
            b"MD0540054200000\n99b\n01>j9\n0O@0OA>YPV\n\n")
    replies, _ = scip.split_replies(data)
    ack, first, second = replies
    assert ack.status == "00" and ack.body == ()
    req = scip.ScanRequest("MD", 540, 542, 0, 0, 2)
    assert first.status == "99" and scip.remaining_of(first) == 1
    assert scip.parse_scan(first, req)[0] == 5025
    stamp, values = scip.parse_scan(second, req)
    assert stamp == 5050 and scip.remaining_of(second) == 0
    np.testing.assert_array_equal(values, [2000, 2001, 60000])


def test_ms_example_c() -> None:
    data = b"MS0540054200001\n00P\n\nMS0540054200000\n99b\n00077\nCBoo014\n\n"
    replies, _ = scip.split_replies(data)
    stamp, values = scip.parse_scan(replies[1], scip.ScanRequest("MS", 540, 542, 0, 0, 1))
    assert stamp == 7
    np.testing.assert_array_equal(values, [1234, 4095, 1])


def test_other_replies_d() -> None:
    replies, _ = scip.split_replies(b"TM1\n00P\nm2@0?\n\nBM\n02R\n\nGD0000108100\n04T\n\n")
    assert scip.parse_timestamp(replies[0].body[0]) == 16_000_000
    assert replies[1].status == "02"
    assert replies[2].status == "04"


def test_full_scan_layout_e() -> None:
    values = np.arange(1081) + 100
    block = scip.data_block(scip.encode_values(values, 3))
    lines = block.split(b"\n")[:-1]
    assert len(lines) == 51
    assert all(len(x) == 65 for x in lines[:50]) and len(lines[50]) == 44
    np.testing.assert_array_equal(scip.parse_data(lines, 3, 1081), values)


def test_real_utm30lx_capture() -> None:
    replies, rest = scip.split_replies(REAL_CAPTURE)
    assert rest == b"" and len(replies) == 1
    reply = replies[0]
    assert reply.echo.endswith(b";741478125000")
    req = scip.ScanRequest("MD", 0, 1080, 4, 1, 0)
    stamp, values = scip.parse_scan(reply, req)
    assert stamp == 13758
    assert values.size == 271 == req.count
    assert values.min() == 141 and values.max() == 4073
    assert values[135] == 932


def test_a_damaged_capture_is_a_protocol_error() -> None:
    damaged = REAL_CAPTURE.replace(b"03E03U", b"03E03V", 1)
    replies, _ = scip.split_replies(damaged)
    with pytest.raises(ProtocolError, match="checksum"):
        scip.parse_scan(replies[0], scip.ScanRequest("MD", 0, 1080, 4, 1, 0))


def test_wrong_value_count_is_a_protocol_error() -> None:
    data = b"GD0540054201\n00P\n01>8G\n0?X1Dh001e\n\n"
    replies, _ = scip.split_replies(data)
    with pytest.raises(ProtocolError):
        scip.parse_scan(replies[0], scip.ScanRequest("GD", 540, 543, 1))


def test_clock_unwrapping() -> None:
    unwrap = scip.ClockUnwrapper()
    stamps = [scip.CLOCK_WRAP - 50, scip.CLOCK_WRAP - 25, 0, 25, 50]
    assert [unwrap(s) for s in stamps] == [scip.CLOCK_WRAP - 50, scip.CLOCK_WRAP - 25,
                                           scip.CLOCK_WRAP, scip.CLOCK_WRAP + 25,
                                           scip.CLOCK_WRAP + 50]


def test_error_codes_become_no_return() -> None:
    r = scip.values_to_metres(np.array([1, 2, 3, 4, 5, 22, 23, 30000]))
    np.testing.assert_array_equal(r, np.float32([0, 0, 0, 0, 0, 0, 0.023, 30.0]))


# --- fuzzing: any bytes give a parsed value or a ProtocolError, nothing else -----------------

def _parse_everything(data: bytes) -> None:
    replies, _ = scip.split_replies(data)
    for reply in replies:
        for req in (scip.ScanRequest("MD", 0, 1080, 4, 1, 0), scip.ScanRequest("GD", 540, 542, 1)):
            try:
                scip.parse_scan(reply, req)
            except ProtocolError:
                pass
        try:
            scip.parse_info(reply.body)
        except ProtocolError:
            pass
        scip.remaining_of(reply)


@FUZZ
@given(st.binary(max_size=600))
def test_fuzz_any_bytes(data: bytes) -> None:
    try:
        _parse_everything(data)
    except ProtocolError:
        pass


@FUZZ
@given(st.lists(st.tuples(st.integers(0, len(REAL_CAPTURE) - 1), st.integers(0, 255)),
                min_size=1, max_size=4))
def test_fuzz_damaged_real_capture(edits: list[tuple[int, int]]) -> None:
    data = bytearray(REAL_CAPTURE)
    for i, b in edits:
        data[i] = b
    try:
        _parse_everything(bytes(data))
    except ProtocolError:
        pass


@FUZZ
@given(st.lists(st.integers(0, 262143), min_size=0, max_size=300))
def test_fuzz_encode_decode_round_trip(values: list[int]) -> None:
    payload = scip.encode_values(np.array(values, dtype=np.int64), 3)
    lines = scip.data_block(payload).split(b"\n")[:-1]
    np.testing.assert_array_equal(scip.parse_data(lines, 3, len(values)), values)


@FUZZ
@given(st.binary(max_size=80), st.sampled_from([2, 3, 4]))
def test_fuzz_decode_values(data: bytes, nchars: int) -> None:
    try:
        scip.decode_values(data, nchars)
    except ProtocolError:
        pass
