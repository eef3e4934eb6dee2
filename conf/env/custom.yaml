# Any map folder in the step-1 format: env=custom env.path=DIR
# The results are labelled with the folder's name unless env.name=... is given.
path: ???     # mandatory: env.path=DIR
name: ${dicpp_basename:${oc.select:env.path,custom}}
# env.division=auto searches for the division (map.yaml zones: auto searches either way)
