# Run every work unit in the stage's own process (debugging, small tests).
workers: 0
scheduler_address: null
memory_limit: auto
progress: true
