# Every rule at small sizes, in minutes, into a scratch folder (CI).
results: work/smoke/results
figures: work/smoke/paper_figures
work: work/smoke
gallery: [cow, human-pose-1, patch]
render:
  size: 160
