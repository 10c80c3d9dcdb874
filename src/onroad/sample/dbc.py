"""The sample logger's CAN layout: a DBC with VW/Porsche-like message and signal names, and the
``signal_map.yml`` that ties them to the canonical names of the raw-data contract.

The map exercises every feature of the contract: "Message.Signal" strings, a ``scale`` that
flips the current sign (the DBC counts charging positive), a unit scale (DCDC power in kW), and
``values`` tables by raw integer (suspension level) and by DBC value name (drive mode, spoiler).
Signals the preset does not log are left out of the DBC (a single-speed car has no gear).
"""

from __future__ import annotations

from dataclasses import dataclass

import cantools

# (name, start_bit, length, signed, scale, offset, min, max, unit, canonical, VAL_ table)
SignalDef = tuple
MESSAGES: list[tuple[str, int, float, list[SignalDef]]] = [
    # name, frame id, rate in Hz, signals (Intel byte order throughout)
    ("ESP_21", 0x0FD, 10.0, [
        ("ESP_21_BZ", 8, 4, False, 1, 0, 0, 15, "", None, None),
        ("ESP_v_Signal", 32, 16, False, 0.01, 0, 0, 655.32, "km/h", "vehicle_speed", None),
    ]),
    ("ESP_05", 0x106, 10.0, [
        ("ESP_05_BZ", 8, 4, False, 1, 0, 0, 15, "", None, None),
        ("ESP_Bremsdruck", 16, 10, False, 0.3, 0, 0, 306.9, "bar", None, None),
        ("ESP_Fahrer_bremst", 28, 1, False, 1, 0, 0, 1, "", "brake_pedal_activated", None),
    ]),
    ("LWI_01", 0x086, 10.0, [
        ("LWI_Lenkradwinkel", 16, 16, True, 0.1, 0, -800, 800, "deg", "steering_wheel_angle", None),
    ]),
    ("MO_HA_01", 0x0A8, 10.0, [
        ("MO_HA_01_BZ", 8, 4, False, 1, 0, 0, 15, "", None, None),
        ("MO_HA_Ist_Moment", 16, 16, True, 0.1, 0, -1000, 1000, "Nm", "rear_motor_torque", None),
    ]),
    ("MO_HA_02", 0x0A9, 10.0, [
        ("MO_HA_Drehzahl", 16, 16, False, 0.5, 0, 0, 32767, "rpm", "engine_rpm", None),
    ]),
    ("Getriebe_11", 0x0AD, 10.0, [
        ("GE_Gang_Ist", 12, 4, False, 1, 0, 0, 15, "", "gear_selected", None),
        ("GE_Neutral", 16, 1, False, 1, 0, 0, 1, "", "gear_selected_neutral", None),
    ]),
    ("Motor_20", 0x121, 10.0, [
        ("MO_Fahrpedalrohwert_01", 12, 8, False, 0.4, 0, 0, 101.6, "%", "accelerator_pedal", None),
    ]),
    ("BMS_01", 0x191, 10.0, [
        ("BMS_IstStrom", 16, 16, False, 0.1, -3000, -3000, 3553.5, "A", "hv_battery_current", None),
        ("BMS_IstSpannung", 32, 12, False, 0.25, 0, 0, 1023.75, "V", "hv_battery_voltage", None),
    ]),
    ("BMS_02", 0x5CA, 10.0, [
        ("BMS_SOC_HiRes", 16, 11, False, 0.05, 0, 0, 102.35, "%", "hv_battery_soc", None),
    ]),
    ("DCDC_01", 0x2AE, 10.0, [
        ("DC_HV_Leistung", 16, 16, False, 0.001, 0, 0, 65.535, "kW", "dcdc_power_hv", None),
    ]),
    ("Fahrwerk_01", 0x396, 1.0, [
        ("FW_Niveau", 8, 3, False, 1, 0, 0, 7, "", "suspension_level",
         {1: "Hochniveau", 2: "Normalniveau", 3: "Tiefniveau", 4: "Tiefniveau_2"}),
    ]),
    ("Fahrprofil_01", 0x3DC, 1.0, [
        ("FP_Fahrprofil", 8, 3, False, 1, 0, 0, 7, "", "drive_mode",
         {0: "Range", 1: "Normal", 2: "Sport", 3: "Sport_Plus"}),
    ]),
    ("Spoiler_01", 0x3F0, 1.0, [
        ("SPL_Position", 8, 2, False, 1, 0, 0, 3, "", "spoiler_level",
         {0: "eingefahren", 1: "Eco", 2: "Performance"}),
    ]),
    ("Kuehlung_01", 0x3E5, 1.0, [
        ("KL_Luftklappe_1", 8, 8, False, 0.5, 0, 0, 127.5, "%", "air_intake_level_1", None),
        ("KL_Luftklappe_2", 16, 8, False, 0.5, 0, 0, 127.5, "%", "air_intake_level_2", None),
    ]),
    ("Kombi_01", 0x30B, 1.0, [
        ("KBI_Kilometerstand", 8, 20, False, 1, 0, 0, 1048575, "km", None, None),
        ("KBI_Aussentemperatur", 28, 8, False, 0.5, -50, -50, 77.5, "degC", None, None),
    ]),
]

SIGNAL_MAP_ENTRIES: dict[str, object] = {
    "vehicle_speed": "ESP_21.ESP_v_Signal",
    "brake_pedal_activated": "ESP_05.ESP_Fahrer_bremst",
    "steering_wheel_angle": "LWI_01.LWI_Lenkradwinkel",
    "rear_motor_torque": {"message": "MO_HA_01", "signal": "MO_HA_Ist_Moment"},
    "engine_rpm": "MO_HA_02.MO_HA_Drehzahl",
    "gear_selected": "Getriebe_11.GE_Gang_Ist",
    "gear_selected_neutral": "Getriebe_11.GE_Neutral",
    "accelerator_pedal": "Motor_20.MO_Fahrpedalrohwert_01",
    "hv_battery_current": {"message": "BMS_01", "signal": "BMS_IstStrom", "scale": -1.0},
    "hv_battery_voltage": "BMS_01.BMS_IstSpannung",
    "hv_battery_soc": "BMS_02.BMS_SOC_HiRes",
    "dcdc_power_hv": {"message": "DCDC_01", "signal": "DC_HV_Leistung", "scale": 1000.0},
    "suspension_level": {"message": "Fahrwerk_01", "signal": "FW_Niveau",
                         "values": {1: "high", 2: "medium", 3: "low", 4: "very_low"}},
    "drive_mode": {"message": "Fahrprofil_01", "signal": "FP_Fahrprofil",
                   "values": {"Range": "range", "Normal": "normal", "Sport": "sport",
                              "Sport_Plus": "sport_plus"}},
    "spoiler_level": {"message": "Spoiler_01", "signal": "SPL_Position",
                      "values": {"eingefahren": "retracted", "Eco": "eco",
                                 "Performance": "performance"}},
    "air_intake_level_1": "Kuehlung_01.KL_Luftklappe_1",
    "air_intake_level_2": "Kuehlung_01.KL_Luftklappe_2",
}
"""canonical name -> map entry, exactly as written to ``can/signal_map.yml``."""

SUSPENSION_RAW = {"high": 1, "medium": 2, "low": 3, "very_low": 4}
DRIVE_MODE_RAW = {"range": 0, "normal": 1, "sport": 2, "sport_plus": 3}
SPOILER_RAW = {"retracted": 0, "eco": 1, "performance": 2}


@dataclass(frozen=True)
class Layout:
    """The DBC text, the parsed database, the signal map and the message list of a preset."""

    dbc_text: str
    db: cantools.database.Database
    signal_map: dict[str, object]
    messages: list[tuple[str, int, float, list[SignalDef]]]


def build_layout(logged: list[str]) -> Layout:
    """DBC + map for the canonical signals in ``logged`` (signals not logged are dropped, and
    messages left without any canonical signal too, except the unmapped ``Kombi_01``)."""
    logged_set = set(logged)
    messages = []
    for name, fid, rate, sigs in MESSAGES:
        keep = [s for s in sigs if s[9] is None or s[9] in logged_set]
        if name != "Kombi_01" and not any(s[9] is not None for s in keep):
            continue
        messages.append((name, fid, rate, keep))
    lines = ['VERSION "onroad sample logger 1.0"', "", "NS_ :", "", "BS_:", "",
             "BU_: Logger ESP MO_HA GE BMS DCDC FW KBI", ""]
    vals = []
    for name, fid, rate, sigs in messages:
        lines.append(f"BO_ {fid} {name}: 8 Vector__XXX")
        for sname, start, length, signed, scale, offset, lo, hi, unit, _can, table in sigs:
            sign = "-" if signed else "+"
            lines.append(f' SG_ {sname} : {start}|{length}@1{sign} ({scale:g},{offset:g}) '
                         f'[{lo:g}|{hi:g}] "{unit}" Logger')
            if table:
                entries = " ".join(f'{k} "{v}"' for k, v in table.items())
                vals.append(f"VAL_ {fid} {sname} {entries} ;")
        lines.append("")
    for name, fid, rate, _ in messages:
        lines.append(f'CM_ BO_ {fid} "{name}, sent every {1000.0 / rate:g} ms";')
    lines.append("")
    lines.extend(vals)
    text = "\n".join(lines) + "\n"
    db = cantools.database.load_string(text, database_format="dbc", strict=True)
    smap = {k: v for k, v in SIGNAL_MAP_ENTRIES.items() if k in logged_set}
    return Layout(dbc_text=text, db=db, signal_map=smap, messages=messages)
