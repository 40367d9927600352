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
