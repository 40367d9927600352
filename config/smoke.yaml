# Every rule at small sizes, in minutes, into a scratch folder (CI).
results: work/smoke/results
figures: work/smoke/paper_figures
work: work/smoke
gallery: [cow, human-pose-1, patch]
render:
  size: 160
solver: auto
centres: {cow: 1500, patch: 840, human-pose-1: 5000}
figure1: {mesh: patch, y: 840, scales: [0.05, 1.0]}
figure2: {n: 401, t: [0.1, 0.2]}
figure4: {meshes: [patch], scales: [0.1]}
limits: {meshes: [patch], scales: [1.05], solver: clarabel}
solver_agreement: {mesh: patch, scales: [0.05], solvers: [clarabel, osqp]}
support_growth: {mesh: patch, smallest: 0.01, largest: 0.1, steps: 4}
# --- robustness (rules/robustness.smk) ---
# --- applications (rules/applications.smk) ---
# --- timing (rules/timing.smk) ---
table1:
  series: [{shape: bunny, sizes: [400, 800, 1600]}, {shape: cow, sizes: [800, 1600]}]
  scales: [0.25, 0.00390625]
  whole_mesh_scales: [0.25]
  heat_t: [0.25, 0.00390625]
  centres: 2
  slow_centres: 1
  repeats: 1
  repeat_below_seconds: 1.0
  cap_seconds: 2
  seed: 0
figure6: {mesh: cow, y: 1500, heat_t: [0.015625, 0.0625], heat_threshold: 0.1,
          area_tolerance: 0.05, levels: [0.5], points_per_isoline: 40}
bench_solvers: false