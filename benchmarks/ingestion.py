"""Benchmark: CAN ingestion speed, project path vs. a plain per-frame decode loop.

Generates one large recording itself (a realistic DBC with eight 10 Hz and four 1 Hz messages,
Intel and Motorola, signed, enumerations, one 29-bit ID; ``--frames`` frames, default 1 million
= about 3.3 h of driving), writes it as BLF and MF4, then times in one run:

(a) the project path: ``read_recording`` + ``VectorDecoder.decode`` into per-signal arrays
    (for MF4 also asammdf's vectorised ``extract_bus_logging`` via ``decode_bus_logging``);
(b) the baseline: a plain loop over python-can's ``BLFReader`` (BLF) or over asammdf's raw
    CAN_DataFrame records (MF4) with ``db.decode_message`` per frame, appending to per-signal
    lists.

Prints frames/s of every variant and the ratios; the last line is exactly ``speedup <ratio>``
(the BLF figure). Run: ``.venv/bin/python benchmarks/ingestion.py [--frames N] [--keep DIR]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import can
import cantools
import numpy as np
from asammdf import MDF
from rich.console import Console

from onroad.can.decode import VectorDecoder
from onroad.can.encode import encode_signals
from onroad.can.frames import FrameBatch
from onroad.can.io import read_recording, write_recording
from onroad.can.mf4 import decode_bus_logging
from onroad.can.signal_map import SignalRef

DBC = """VERSION ""
NS_ :
BS_:
BU_: ECU
BO_ 253 ESP_21: 8 ECU
 SG_ ESP_v_Signal : 0|16@1+ (0.01,0) [0|655.32] "km/h" ECU
 SG_ ESP_Counter : 52|4@1+ (1,0) [0|15] "" ECU
BO_ 168 MO_HA_01: 8 ECU
 SG_ MO_Ist_Moment : 0|14@1- (0.25,0) [-2048|2047.75] "Nm" ECU
 SG_ MO_Drehzahl : 16|16@1+ (0.5,0) [0|32767.5] "1/min" ECU
 SG_ MO_Gang : 32|3@1+ (1,0) [0|7] "" ECU
 SG_ MO_Neutral : 35|1@1+ (1,0) [0|1] "" ECU
 SG_ MO_Fahrpedal : 40|8@1+ (0.4,0) [0|100] "%" ECU
BO_ 401 BMS_10: 8 ECU
 SG_ BMS_IstStrom : 7|16@0- (0.1,0) [-3276.8|3276.7] "A" ECU
 SG_ BMS_IstSpannung : 23|12@0+ (0.25,0) [0|1023.75] "V" ECU
 SG_ BMS_SOC : 39|8@0+ (0.5,0) [0|100] "%" ECU
BO_ 134 LWI_01: 8 ECU
 SG_ LWI_Lenkradwinkel : 0|16@1- (0.1,0) [-3276.8|3276.7] "deg" ECU
 SG_ LWI_Geschw : 16|16@1+ (0.1,0) [0|1000] "deg/s" ECU
BO_ 259 ESP_05: 8 ECU
 SG_ ESP_Bremsdruck : 0|12@1+ (0.1,0) [0|409.5] "bar" ECU
 SG_ ESP_Fahrer_bremst : 12|1@1+ (1,0) [0|1] "" ECU
 SG_ ESP_Laengsbeschl : 16|10@1- (0.03125,0) [-16|15.97] "m/s2" ECU
BO_ 264 MO_HA_02: 8 ECU
 SG_ MO_Temp_Stator : 7|8@0+ (1,-40) [-40|215] "degC" ECU
 SG_ MO_Strom : 15|16@0- (0.1,0) [-3276.8|3276.7] "A" ECU
BO_ 300 DCDC_02: 8 ECU
 SG_ DCDC_Strom_HV : 0|12@1+ (0.01,0) [0|40.95] "A" ECU
 SG_ DCDC_Spannung_LV : 12|10@1+ (0.02,0) [0|20.46] "V" ECU
BO_ 2566853172 DCDC_01: 8 ECU
 SG_ DCDC_Leistung : 0|16@1+ (2,0) [0|131070] "W" ECU
BO_ 960 FW_01: 8 ECU
 SG_ FW_Niveau : 0|3@1+ (1,0) [0|7] "" ECU
 SG_ FW_Fahrmodus : 8|2@1+ (1,0) [0|3] "" ECU
 SG_ FW_Luft1 : 24|8@1+ (0.5,0) [0|100] "%" ECU
BO_ 961 KL_01: 8 ECU
 SG_ KL_Aussentemp : 0|8@1+ (0.5,-40) [-40|87.5] "degC" ECU
 SG_ KL_Leistung : 8|16@1+ (1,0) [0|65535] "W" ECU
BO_ 962 GW_01: 8 ECU
 SG_ GW_Kilometer : 0|24@1+ (0.1,0) [0|1677721.5] "km" ECU
BO_ 963 SP_01: 8 ECU
 SG_ SP_Spoiler : 0|4@1+ (1,0) [0|15] "" ECU
VAL_ 960 FW_Niveau 1 "Hoch" 2 "Mittel" 3 "Tief" 4 "SehrTief" ;
VAL_ 960 FW_Fahrmodus 0 "Range" 1 "Normal" 2 "Sport" 3 "SportPlus" ;
"""
RATE_HZ = {"ESP_21": 10, "MO_HA_01": 10, "BMS_10": 10, "LWI_01": 10, "ESP_05": 10, "MO_HA_02": 10,
           "DCDC_02": 10, "DCDC_01": 10, "FW_01": 1, "KL_01": 1, "GW_01": 1, "SP_01": 1}
T0_S = 1_700_000_000.0


def make_frames(db: cantools.database.Database, n_frames: int, seed: int = 0) -> FrameBatch:
    """A recording of about ``n_frames`` frames: every signal a random walk inside its range."""
    rng = np.random.default_rng(seed)
    duration_s = n_frames / sum(RATE_HZ.values())
    batches = []
    for k, (name, rate) in enumerate(RATE_HZ.items()):
        msg = db.get_message_by_name(name)
        n = int(round(duration_s * rate))
        t = T0_S + k * 0.0037 + np.arange(n) / rate + rng.uniform(-1e-3, 1e-3, n)
        values = {}
        for sig in msg.signals:
            if sig.choices:
                values[sig.name] = rng.choice(np.array([str(v) for v in sig.choices.values()]), n)
                continue
            lo, hi = float(sig.minimum), float(sig.maximum)
            walk = np.cumsum(rng.normal(0, (hi - lo) / 200, n))
            values[sig.name] = lo + np.abs((walk - lo) % (2 * (hi - lo)) - (hi - lo))  # reflect into range
        batches.append(encode_signals(db, name, values, t))
    return FrameBatch.concat(batches).sorted_by_time()


def baseline_blf(path: Path, db) -> dict[str, list]:
    out: dict[str, list] = {}
    with can.BLFReader(str(path)) as reader:
        for m in reader:
            for k, v in db.decode_message(m.arbitration_id, m.data).items():
                out.setdefault(k, []).append(v)
    return out


def baseline_mf4(path: Path, db) -> dict[str, list]:
    out: dict[str, list] = {}
    with MDF(str(path)) as mdf:
        sig = mdf.get("CAN_DataFrame", 0, raw=True)
        ids = sig.samples["CAN_DataFrame.ID"] & 0x1FFFFFFF
        lengths = sig.samples["CAN_DataFrame.DataLength"]
        data = sig.samples["CAN_DataFrame.DataBytes"]
        for ident, length, payload in zip(ids.tolist(), lengths.tolist(), data):
            for k, v in db.decode_message(ident, payload[:length].tobytes()).items():
                out.setdefault(k, []).append(v)
    return out


def project(path: Path, decoder: VectorDecoder) -> dict:
    return decoder.decode(read_recording(path).frames)


def timed(console: Console, label: str, fn, *args):
    with console.status(label):
        t = time.perf_counter()
        result = fn(*args)
        dt = time.perf_counter() - t
    return result, dt


def check_equal(ours: dict, theirs: dict[str, list], label: str) -> float:
    """Largest difference between the two paths' physical values (0 for enumerations)."""
    worst = 0.0
    for name, sig in ours.items():
        ref = theirs[name.split(".")[1]]
        if sig.is_enum:
            assert sig.values.tolist() == [str(v) for v in ref], f"{label}: {name} differs"
        else:
            worst = max(worst, float(np.max(np.abs(sig.values - np.asarray(ref, dtype=float)))))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=1_000_000, help="frames in the recording (default 1e6)")
    ap.add_argument("--keep", type=Path, default=None, help="folder to keep the generated files in")
    args = ap.parse_args()
    console = Console(stderr=True)
    db = cantools.database.load_string(DBC)
    refs = {f"{m.name}.{s.name}": SignalRef(message=m.name, signal=s.name) for m in db.messages for s in m.signals}
    decoder = VectorDecoder([db], refs)
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        dbc_path = folder / "benchmark.dbc"
        dbc_path.write_text(DBC)
        frames, dt = timed(console, "generating frames", make_frames, db, args.frames)
        n = len(frames)
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} "
              "(other processes make all figures noisier)")
        print(f"recording: {n} frames, {len(db.messages)} messages, {len(refs)} signals "
              f"({n / sum(RATE_HZ.values()) / 3600:.2f} h of driving), generated in {dt:.1f} s")
        results = {}
        for suffix in (".blf", ".mf4"):
            path = folder / f"drive{suffix}"
            _, dt = timed(console, f"writing {suffix}", write_recording, path, frames)
            print(f"{suffix}: written in {dt:.2f} s ({path.stat().st_size / 1e6:.1f} MB)")
            ours, t_ours = timed(console, f"{suffix}: read_recording + VectorDecoder", project, path, decoder)
            base_fn = baseline_blf if suffix == ".blf" else baseline_mf4
            base, t_base = timed(console, f"{suffix}: baseline loop with decode_message", base_fn, path, db)
            diff = check_equal(ours, base, suffix)
            results[suffix] = t_base / t_ours
            print(f"{suffix}: project path  {n / t_ours:12,.0f} frames/s ({t_ours:.2f} s)")
            print(f"{suffix}: baseline loop {n / t_base:12,.0f} frames/s ({t_base:.2f} s)")
            print(f"{suffix}: ratio {t_base / t_ours:.1f}x  (max |difference| {diff:.3g})")
            if suffix == ".mf4":
                ex, t_ex = timed(console, ".mf4: asammdf extract_bus_logging", decode_bus_logging,
                                 path, [dbc_path], [db], refs)
                diff = check_equal(ex, base, "extract_bus_logging")
                print(f"{suffix}: asammdf extract_bus_logging {n / t_ex:12,.0f} frames/s ({t_ex:.2f} s), "
                      f"ratio {t_base / t_ex:.1f}x  (max |difference| {diff:.3g})")
    print(f"speedup {results['.blf']:.2f}")


if __name__ == "__main__":
    main()
