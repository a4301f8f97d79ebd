# Quick variant of ../four_link_basin_mfc.yaml (coarser grid).
name: four_link_basin_mfc_quick
scenario: four_link_basin
fixed: {controller: mfc, com_height: 0.7, sim_time: 2.0}
grid:
  x0: {linspace: [-0.22, 0.36, 15]}
  v0: {linspace: [-1.4, 1.4, 15]}
chunk: 225
