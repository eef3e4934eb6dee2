# built-in environment C (docs/maps.md, "Built-in environments A, B, C")
name: C
path: null
# env.division=auto searches for the division (the schema's default: manual)
