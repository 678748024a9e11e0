# The same check on the real MRI knee (Lenhart 2015 / Smith 2019, ../shared/data/jam_healthy_knee).
# Its femoral cartilage is built by offsetting the subchondral bone by 2 mm (not in the data set).
extends: contact_check.yaml
name: contact_check_lenhart
geometry:
  knee: lenhart2015
  femoral_cartilage_thickness: 2 mm
