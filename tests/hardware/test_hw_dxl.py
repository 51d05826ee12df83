"""Dynamixel Protocol 1.0: golden packets of hardware.md §2.7, the emulator's parser fuzzed."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.hardware import dxl
from app.hardware.emulate.ex106 import Ex106Emulator

FUZZ = settings(max_examples=200, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])

H = bytes.fromhex

GOLDEN_INSTRUCTIONS = [
    (1, dxl.INST_PING, b"", "FF FF 01 02 01 FB"),
    (1, dxl.INST_READ, H("00 02"), "FF FF 01 04 02 00 02 F6"),
    (1, dxl.INST_READ, H("02 01"), "FF FF 01 04 02 02 01 F5"),
    (1, dxl.INST_WRITE, H("18 01"), "FF FF 01 04 03 18 01 DE"),
    (1, dxl.INST_WRITE, H("1E 00 08"), "FF FF 01 05 03 1E 00 08 D0"),
    (1, dxl.INST_WRITE, H("1E 43 02"), "FF FF 01 05 03 1E 43 02 93"),
    (1, dxl.INST_WRITE, H("1E BD 0D"), "FF FF 01 05 03 1E BD 0D 0E"),
    (1, dxl.INST_WRITE, H("1E B8 0B"), "FF FF 01 05 03 1E B8 0B 15"),
    (1, dxl.INST_WRITE, H("20 64 00"), "FF FF 01 05 03 20 64 00 72"),
    (1, dxl.INST_WRITE, H("1E 00 08 64 00"), "FF FF 01 07 03 1E 00 08 64 00 6A"),
    (1, dxl.INST_READ, H("24 02"), "FF FF 01 04 02 24 02 D2"),
    (1, dxl.INST_READ, H("24 06"), "FF FF 01 04 02 24 06 CE"),
    (1, dxl.INST_READ, H("2A 02"), "FF FF 01 04 02 2A 02 CC"),
    (1, dxl.INST_READ, H("2E 01"), "FF FF 01 04 02 2E 01 C9"),
    (1, dxl.INST_REG_WRITE, H("1E F4 01"), "FF FF 01 05 04 1E F4 01 E2"),
    (0xFE, dxl.INST_ACTION, b"", "FF FF FE 02 05 FA"),
    (0xFE, dxl.INST_SYNC_WRITE, H("1E 02 01 00 08"), "FF FF FE 07 83 1E 02 01 00 08 4E"),
    (0xFE, dxl.INST_SYNC_WRITE, H("1E 02 01 10 02"), "FF FF FE 07 83 1E 02 01 10 02 44"),
]


def test_golden_packets() -> None:
    for dxl_id, code, params, hexes in GOLDEN_INSTRUCTIONS:
        assert dxl.packet(dxl_id, code, params) == H(hexes), hexes
    # the e-manual's example: ID 1, WRITE, params 0C 64 AA
    assert dxl.packet(1, dxl.INST_WRITE, H("0C 64 AA")) == H("FF FF 01 05 03 0C 64 AA DC")
    assert dxl.packet(1, 0x24) == H("FF FF 01 02 24 D8")
    assert dxl.packet(1, 0, bytes([107, 0])) == H("FF FF 01 04 00 6B 00 8F")
    for err, hexes in [(2, "FF FF 01 02 02 FA"), (8, "FF FF 01 02 08 F4"),
                       (16, "FF FF 01 02 10 EC"), (64, "FF FF 01 02 40 BC")]:
        assert dxl.packet(1, err) == H(hexes)


def test_parser_finds_packets_in_noise() -> None:
    parser = dxl.PacketParser()
    stream = H("00 FF 12") + H("FF FF 01 02 01 FB") + H("FF FF FF 01 04 02 24 02 D2")
    got = parser.feed(stream[:7]) + parser.feed(stream[7:])
    assert [(p.dxl_id, p.code, p.params, p.ok) for p in got] == [
        (1, 1, b"", True), (1, 2, H("24 02"), True)]
    bad = parser.feed(H("FF FF 01 02 01 FA"))
    assert len(bad) == 1 and not bad[0].ok


def _emulator(clock_position: int = 2048) -> Ex106Emulator:
    return Ex106Emulator(position=clock_position)


def test_emulator_golden_replies() -> None:
    emu = _emulator()
    try:
        def ask(hexes: str) -> bytes:
            (pkt,) = dxl.PacketParser().feed(H(hexes))
            return emu.handle(pkt)

        assert ask("FF FF 01 02 01 FB") == H("FF FF 01 02 00 FC")
        assert ask("FF FF 01 04 02 00 02 F6") == H("FF FF 01 04 00 6B 00 8F")
        assert ask("FF FF 01 04 03 18 01 DE") == H("FF FF 01 02 00 FC")
        assert ask("FF FF 01 05 03 1E 00 08 D0") == H("FF FF 01 02 00 FC")
        assert ask("FF FF 01 04 02 24 02 D2") == H("FF FF 01 04 00 00 08 F2")
        assert ask("FF FF 01 04 02 2A 02 CC") == H("FF FF 01 04 00 94 21 45")
        assert ask("FF FF 01 04 02 2E 01 C9") == H("FF FF 01 03 00 00 FB")  # not moving
        # angle limit: CW limit 500, then a goal below it
        assert ask(dxl.packet(1, 3, H("06 F4 01")).hex()) == H("FF FF 01 02 00 FC")
        assert ask(dxl.packet(1, 3, H("1E 10 00")).hex()) == H("FF FF 01 02 02 FA")
        # a read-only address: range error; an unknown instruction: instruction error
        assert ask(dxl.packet(1, 3, H("24 00 00")).hex()) == H("FF FF 01 02 08 F4")
        assert ask(dxl.packet(1, 0x33).hex()) == H("FF FF 01 02 40 BC")
        assert ask("FF FF 01 02 01 FA") == H("FF FF 01 02 10 EC")  # checksum error
        assert ask("FF FF 01 02 05 F7") == H("FF FF 01 02 40 BC")  # ACTION with nothing
        assert ask("FF FF 02 02 01 FA") == b""  # another id
        assert ask("FF FF FE 07 83 1E 02 01 10 02 44") == b""  # sync write: no reply
        assert emu.table[dxl.GOAL_POSITION] == 0x10
    finally:
        emu.stop()


@FUZZ
@given(st.binary(max_size=300))
def test_fuzz_emulator_parser_never_raises(data: bytes) -> None:
    emu = _emulator()
    try:
        for pkt in dxl.PacketParser().feed(data):
            reply = emu.handle(pkt)
            if reply:
                (back,) = dxl.PacketParser().feed(reply)
                assert back.ok and back.dxl_id == 1
    finally:
        emu.stop()


@FUZZ
@given(st.integers(0, 252), st.integers(0, 0x7F), st.binary(max_size=40))
def test_fuzz_packet_round_trip(dxl_id: int, code: int, params: bytes) -> None:
    (pkt,) = dxl.PacketParser().feed(dxl.packet(dxl_id, code, params))
    assert (pkt.dxl_id, pkt.code, pkt.params, pkt.ok) == (dxl_id, code, params, True)
