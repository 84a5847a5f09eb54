#!/usr/bin/env python3
"""Writes the hand-made seed corpus of the call_sequence target (fuzz/corpus/call_sequence/).

Byte format (see fuzz_targets/call_sequence.rs and the shared decoder fuzz/src/input.rs): an op byte (op = b % 32, instance slot =
(b >> 5) & 1, bit 6: an instance made on demand is Model Exchange) followed by that op's
argument bytes. Reals are a selector byte (an index into
REALS, or raw bits), value references an index into VRS, lengths a byte % 5.
"""
import pathlib

OUT = pathlib.Path(__file__).resolve().parent / "corpus" / "call_sequence"

# Indices into REALS / VRS of the harness.
R = {"0": 0, "0.01": 7, "0.05": 8, "0.3": 10, "-0.3": 11, "10": 13, "1e3": 15, "1e300": 19,
     "max": 21, "subn": 24, "nan": 27, "inf": 29, "-0.6047": 32, "1e-3": 5, "797.18": 35,
     "1.5": 45, "1e-9": 47}
V = {1: 0, 2: 1, 10: 2, 11: 3, 12: 4, 13: 5, 16: 8, 17: 9, 18: 10, 19: 11, 100: 12, 101: 13,
     104: 16, 110: 22, 111: 23, 113: 25, 200: 28, 202: 30, 0: 31, 0xDEAD: 39,
     3: 2,
     # the optional terms of docs/model.md D16-D18 (appended to VRS)
     21: 56, 22: 57, 130: 58, 131: 59, 132: 60, 133: 61, 134: 62, 135: 63, 140: 64, 141: 65,
     142: 66, 143: 67, 144: 68}

QUICK_INIT = [30, R["0"], R["0"], 0]
OUTPUTS = [8, 4, 0, V[10], V[11], V[12], V[19]]

seeds = {
    # init, inputs, outputs, steps, FMU state get/serialize/deserialize/set/free, terminate
    "basic_cycle": QUICK_INIT + [31, R["0.01"], R["0.3"]] + OUTPUTS + [26, 1, R["1e-3"]]
    + OUTPUTS + [16, 2, 20, 5, 0, 4, 21, 2, 0, 17, 5, 0, 18, 5, 0, 1, 6, 1],
    # parameters before initialization (one NaN: rejected), integer/boolean, derivatives
    "params_and_derivatives": [12, 2, 0, V[100], V[113], R["797.18"], R["nan"], 7,
                               12, 2, 0, V[100], V[113], R["797.18"], R["1e3"],
                               13, 1, 0, V[110], 2, 14, 1, 0, V[111], 0, 4, 5,
                               24, 2, 0, V[1], V[2], 1, 2, R["0.3"], R["10"],
                               26, 1, R["1e-3"], 25, 2, 0, V[10], V[13], 1, 1,
                               23, 2, 2, 0, V[10], V[16], V[1], V[2], R["1.5"], R["-0.3"],
                               8, 1, 0, V[202]],
    # illegal calls, NULL arrays with n > 0, NULL component, logging, status calls
    "illegal_and_null": [8, 1, 0, V[10], 7, 12, 2, 1, V[1], V[2], R["0"], R["0"],
                         29, 6, 29, 10, 2, 1, 3, 1, 2, 4, 0x61, 0x62, 0x63, 0x25, 0,
                         30, R["0"], R["0"], 0, 28, 1, 2, 28, 0, 0, 28, 3, 3, 28, 0x81, 2,
                         27, 26, 4, R["nan"], R["1e-3"], 0, 0x00, 0x00, 0x00, 0x10,
                         32 + 30, R["0"], R["0"], 0, 32 + 17, 3, 0],
    # serialized states: tampered fields with a fixed checksum, corrupt blobs
    "tampered_state": QUICK_INIT + [16, 2, 20, 5, 0, 4, 22, 0, 1, 3, R["nan"], 21, 2, 1,
                                    22, 0, 0, 2, 21, 2, 2, 17, 5, 1, 8, 1, 0, V[10],
                                    21, 0x12, 0, 7, 0x40, 21, 1, 21, 0, 3, 1, 2, 3],
    # extreme inputs: huge velocity, compressed gas, subnormals
    "extreme_inputs": QUICK_INIT + [31, R["-0.6047"], R["1e300"], 31, R["0"], R["max"],
                                    31, R["subn"], R["subn"]] + OUTPUTS
    + [26, 1, R["1e300"], 26, 1, R["1e-9"], 9, 1, 0, V[17]],
}

ME = 64  # op-byte bit: an instance created on demand is Model Exchange (fmuType 0)
# Quick init on an ME instance, then NewDiscreteStates + EnterContinuousTimeMode (flag bit 1).
ME_INIT_CT = [ME + 30, R["0"], R["0"], 2]


def me(sel, n=0):
    """op 27: Model Exchange function sel % 11 (0 EnterEventMode, 1 NewDiscreteStates,
    2 EnterContinuousTimeMode, 3 CompletedIntegratorStep, 4 SetTime, 5 SetContinuousStates,
    6 GetEventIndicators, 7 GetContinuousStates, 8 GetDerivatives, 9 GetNominals, 10 CancelStep);
    n: the array length byte (% 4, plus 4 with bit 7: 0x84 is the 4 event indicators)."""
    return [27, sel, n]


ME_READS = me(8, 1) + me(6, 2) + me(7, 1) + me(9, 1)
seeds.update({
    # ME: init, event iteration, continuous-time mode, inputs, derivatives/indicators, time,
    # states, integrator step, event mode, FMU state round trip, terminate, free
    "me_basic_cycle": ME_INIT_CT + [31, R["0.01"], R["0.3"]] + ME_READS + OUTPUTS
    + me(0x25, 0) + me(5, 1) + [R["1.5"]] + me(3) + me(0) + [31, R["0"], R["-0.3"]] + me(1)
    + me(2) + ME_READS + [16, 2, 20, 5, 0, 4, 21, 2, 0, 17, 5, 0, 18, 5, 0, 1, 6, 1],
    # ME functions in wrong states and on a CS instance, CS functions on an ME instance, wrong
    # array lengths, NULL arrays, NULL component
    "me_illegal": [ME + 27, 8, 1] + me(3) + [ME + 26, 1, R["1e-3"]] + [7]
    + [32 + 27, 0, 0, 32 + 30, R["0"], R["0"], 0, 32 + 27, 8, 1, 32 + 7]
    + [30, R["0"], R["0"], 2, 24, 1, 0, V[1], 1, R["0.3"], 28, 1, 0, 25, 1, 0, V[10], 1]
    + me(5, 2) + [R["0"], R["0"]] + me(138, 2) + me(6, 3) + me(8, 0) + [7]
    + [30, R["0"], R["0"], 0, 29, 14, 29, 17, 29, 12],
    # ME states: serialize, tamper the interface and the state code, deserialize into ME and CS
    "me_tampered_state": ME_INIT_CT + [16, 2, 20, 5, 0, 4, 22, 0, 6, 1, 21, 2, 1,
                                       32 + 21, 2, 1, 22, 0, 0, 9, 21, 2, 2, 17, 5, 1,
                                       22, 0, 7, R["nan"], 0, R["0"], 21, 2, 3, 22, 0, 1, 0,
                                       R["1e300"], 21, 2, 4],
    # ME: parameters and discrete inputs in continuous-time mode (refused), extreme inputs,
    # huge time and state values
    "me_continuous_time_sets": ME_INIT_CT + [12, 1, 0, V[100], R["797.18"], 7]
    + [ME + 30, R["0"], R["0"], 2, 13, 1, 0, V[110], 2, 7, ME + 30, R["0"], R["0"], 2]
    + [31, R["-0.6047"], R["1e300"], 31, R["0"], R["max"]] + ME_READS
    + me(4, 0) + [R["max"]] + me(0x15, 0) + [R["max"]] + me(5, 1) + [R["inf"]]
    + me(5, 1) + [R["max"]] + ME_READS + me(0) + me(1) + OUTPUTS,
    # the optional terms (D16-D18): low-speed damping, friction, the rebound stop on, inputs
    # past the stop, f_fric and f_stop, a step; tampered u_orifice (NaN), c_ls_rebound (-1)
    # and contact (2) in a serialized state, each refused by deserialization
    "optional_terms": [12, 4, 0, V[130], V[134], V[135], V[141], R["797.18"], R["10"],
                       R["0.01"], R["0.05"], 14, 1, 0, V[140], 1] + QUICK_INIT
    + [31, R["0.3"], R["0.05"], 8, 3, 0, V[21], V[22], V[10], 26, 1, R["1e-3"]]
    + [16, 2, 20, 5, 0, 4, 22, 0, 0x81, 10, R["nan"], 21, 2, 1, 7,
       22, 0, 0x81, 0, 3, 21, 2, 2, 7, 22, 0, 0x81, 12, 0, 2, 21, 2, 3],
    # u_orifice's input derivatives: 0 and -0 accepted (held over a step, D18), 0.3 refused
    "u_orifice_held": [24, 2, 0, V[3], V[3], 1, 2, R["0"], 1, 24, 1, 0, V[3], 1, R["0.3"]],
    # ME with the rebound stop: the four event indicators, a contact reported by the event
    # update, the indicators again; on slot 1 the indicators without end stops (all constant)
    "me_end_stops": [ME + 12, 1, 0, V[141], R["0.05"], 14, 1, 0, V[140], 1] + ME_INIT_CT
    + [31, R["0.3"], R["0.01"]] + me(6, 0x84) + me(0) + me(1) + me(2) + me(6, 0x84) + OUTPUTS
    + me(8, 1) + [16, 2, 20, 5, 0, 4, 21, 2, 0]
    + [32 + ME + 30, R["0"], R["0"], 2, 32 + 27, 6, 0x84],
})

OUT.mkdir(parents=True, exist_ok=True)
for name, data in seeds.items():
    (OUT / name).write_bytes(bytes(data))
    print(f"{OUT / name}: {len(data)} bytes")

# ---- call_sequence3: the FMI 3.0 target (fuzz_targets/call_sequence3.rs) -----------------------
# Op byte: op = b % 32, slot (b >> 5) & 1, bit 6: an instance made on demand is Model Exchange.
# Value references are an index into the harness's pool: the variable table in its order (read
# here from the built FMI 2.0 modelDescription.xml, the same table), then the two event
# indicators, time (0), then value references the table does not have.
import re
import zipfile

OUT3 = pathlib.Path(__file__).resolve().parent / "corpus" / "call_sequence3"
FMU = pathlib.Path(__file__).resolve().parent.parent / "target" / "fmu" / "HydraulicDamper.fmu"
_md = zipfile.ZipFile(FMU).read("modelDescription.xml").decode()
POOL = [int(x) for x in re.findall(r'<ScalarVariable[^>]*valueReference="(\d+)"', _md)]
POOL += [300, 301, 0]
BAD = len(POOL)  # the first value reference the table does not have


def vr(x):
    return POOL.index(x)


ME3 = 64
INIT3 = [28, R["0"], R["0"], 0]            # enter + exit initialization (CS: Step Mode)
ME_INIT3 = [ME3 + 28, R["0"], R["0"], 2]   # ME: + update discrete states + continuous-time mode
OUT_ALL = [30]                             # every Float64 output and event indicator
STATE_CYCLE = [14, 1, 18, 5, 0, 4, 19, 2, 0, 15, 5, 0, 17, 5, 0, 1, 16, 5, 0, 1]


def me3(sel, n=0):
    """op 25: ME function sel % 12 (0 EnterEventMode, 1 UpdateDiscreteStates, 2
    EnterContinuousTimeMode, 3 CompletedIntegratorStep, 4 SetTime, 5 SetContinuousStates,
    6 GetEventIndicators, 7 GetContinuousStates, 8 GetContinuousStateDerivatives, 9 nominals,
    10 number of states, 11 number of event indicators); n the array length byte (% 4)."""
    return [25, sel, n]


seeds3 = {
    # CS: init, inputs, outputs, steps with their outputs, FMU state round trip, derivatives,
    # output derivatives, dependencies, terminate, reset, free
    "cs_basic_cycle": INIT3 + [29, R["0.01"], R["0.3"]] + OUT_ALL + [23, 1, R["1e-3"]] + OUT_ALL
    + STATE_CYCLE
    + [22, 2, 2, 0, vr(10), vr(18), vr(1), vr(2), R["1.5"], R["-0.3"]]
    + [21, 2, 2, 0, vr(10), vr(18), vr(1), vr(2), R["1.5"], R["-0.3"]]
    + [24, 1, 0, vr(10), 1, 2] + [26, vr(10), 2, 26, vr(300), 2, 26, vr(100), 2]
    + [23, 1, R["1e-3"], 5, 7, 0, vr(19), 2, 6, 1],
    # parameters before initialization (one NaN: refused), Int32/Boolean, bad value references
    "cs_params": [8, 2, 0, vr(100), vr(113), R["797.18"], R["nan"], 6,
                  8, 2, 0, vr(100), vr(113), R["797.18"], R["1e3"],
                  10, 1, 0, vr(110), 2, 2, 12, 1, 0, vr(111), 0, 2, 9, 1, 0, vr(110), 2,
                  8, 1, 0, BAD + 3, 2, 8, 1, 0, vr(300), 2, 8, 1, 0, vr(0), 2, 6,
                  28, R["0"], R["1.5"], 1, 7, 2, 0, vr(0), vr(17), 2, 9, 1, 0, vr(17), 2,
                  8, 1, 0, vr(100), R["797.18"], 23, 0, R["0"], R["max"]],
    # wrong states, ME functions on CS, NULL instance, unsupported functions, other types,
    # nValues != nValueReferences, NULL arrays, DoStep with a NULL output
    "cs_illegal": [7, 1, 0, vr(10), 2, 5, 23, 1, R["1e-3"], 6]
    + [25, 0, 0, 25, 6, 2, 6, 27, 5, 27, 8, 27, 12, 27, 14, 27, 15, 31, 2, 0, 31, 16, 0, 6]
    + [13, 0x82, 1, vr(1), 3, 0x61, 0x23, 0x62, 13, 0x05, 0, 13, 0x83, 2, vr(1), vr(2)]
    + INIT3 + [7, 2, 0, vr(10), vr(11), 0, 7, 2, 2, vr(10), vr(11), 2, 23, 0x11, R["1e-3"]]
    + [2, 1, 3, 1, 2, 3, 0x23, 0x25, 0x73, 2, 0x81, 2, 4, 5] + [0, 5, 7, 0x07],
    # serialized states: flipped bytes, tampered fields with a fixed checksum, foreign blobs
    "cs_tampered_state": INIT3 + [14, 1, 18, 5, 0, 4, 20, 0, 0, 3, 19, 2, 1, 20, 0, 1, 5,
                                  R["nan"], 19, 2, 2, 20, 0, 4, R["inf"], 1, R["0"], 19, 2, 3,
                                  20, 0, 2, 9, 0xFF, 19, 2, 4, 19, 0x12, 0, 7, 0x40, 19, 0, 3,
                                  1, 2, 3, 32 + 19, 2, 1, 20, 0, 5, 20, 0, 7, 19, 2, 5],
    # instantiation: bad names, tokens (the FMI 2.0 GUID among them), eventModeUsed,
    # intermediate variables, Scheduled Execution, no logger
    "instantiate": [0, 0, 7, 0, 0, 1, 7, 0, 0, 2, 7, 0, 0, 0x05, 6, 0, 0, 0x05, 2, 0,
                    0, 0x25, 7, 0, 0, 0x45, 7, 0x60, 0, 0x45, 7, 0x90, 0, 0x35, 7, 1,
                    0, 0x15, 7, 2, 7, 1, 0, vr(10), 2],
}
seeds3.update({
    # ME: init, continuous-time mode, states, derivatives, indicators (array and variables),
    # integrator step, event, FMU state round trip, terminate, free
    "me_basic_cycle": ME_INIT3 + [29, R["0.01"], R["0.3"]]
    + me3(6, 2) + me3(7, 1) + me3(8, 1) + me3(9, 1) + OUT_ALL
    + me3(0x24, 0) + me3(5, 1) + [R["1.5"]] + me3(3) + me3(0) + [29, R["0"], R["-0.3"]]
    + me3(1) + me3(11) + me3(10) + me3(2) + me3(6, 2) + [8, 1, 0, vr(19), R["10"]]
    + [22, 2, 2, 0, vr(10), vr(18), vr(1), vr(2), R["1.5"], R["-0.3"]]
    + STATE_CYCLE + me3(0) + [5, 1],
    # ME functions in wrong states, wrong array lengths, NULL outputs of
    # fmi3UpdateDiscreteStates, CS functions on ME, parameters in continuous-time mode
    "me_illegal": [ME3 + 25, 8, 1] + me3(3) + [ME3 + 23, 1, R["1e-3"], 6]
    + ME_INIT3 + me3(5, 2) + [R["0"], R["0"]] + me3(0x86, 2) + me3(6, 3) + me3(10) + [6]
    + [ME3 + 28, R["0"], R["0"], 0] + me3(0x11) + me3(0x51) + me3(0x61) + me3(1) + [6]
    + ME_INIT3 + [8, 1, 0, vr(100), R["797.18"], 6] + ME_INIT3 + [10, 1, 0, vr(110), 2, 2]
    + [24, 1, 0, vr(10), 1, 2, 6] + ME_INIT3 + me3(4, 0) + [R["max"]] + me3(0x14, 0)
    + [R["inf"]] + me3(5, 1) + [R["nan"]] + me3(5, 1) + [R["max"]] + OUT_ALL,
    # ME states: serialize, tamper the interface and the state code, deserialize into ME and CS
    "me_tampered_state": ME_INIT3 + [14, 1, 18, 5, 0, 4, 20, 0, 3, 1, 19, 2, 1,
                                     32 + 19, 2, 1, 20, 0, 0, 9, 19, 2, 2, 15, 5, 1,
                                     20, 0, 1, 0, R["nan"], 19, 2, 3, 20, 0, 0, 1, 19, 2, 4],
})

OUT3.mkdir(parents=True, exist_ok=True)
for name, data in seeds3.items():
    assert all(0 <= b < 256 for b in data), name
    (OUT3 / name).write_bytes(bytes(data))
    print(f"{OUT3 / name}: {len(data)} bytes")
