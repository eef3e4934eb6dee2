# built-in environment C (README, Maps)
name: C
path: null
# env.division=auto searches for the division (the schema's default: manual)
