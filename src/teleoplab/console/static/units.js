// Readable labels from the project's unit-suffixed names (docs/DEVELOPING.md: "units and frames
// in names"): "grip_force_n" -> "grip force (N)", "rmse_m" -> "rmse (m)".

const UNIT_SUFFIXES = [['_nm', 'N·m'], ['_n', 'N'], ['_mm', 'mm'], ['_m', 'm'], ['_rad', 'rad'],
  ['_deg', '°'], ['_ms', 'ms'], ['_s', 's'], ['_hz', 'Hz'], ['_a', 'A'], ['_v', 'V']];

export function fieldLabel(name) {
  const [suffix, unit] = UNIT_SUFFIXES.find(([sfx]) => name.endsWith(sfx)) || ['', ''];
  const stem = name.slice(0, name.length - suffix.length).replaceAll('_', ' ');
  return unit ? `${stem} (${unit})` : stem;
}
