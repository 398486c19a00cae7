# dask.distributed: a LocalCluster of `workers` processes, one thread each; set
# scheduler_address (e.g. tcp://10.0.0.5:8786) to use a running cluster instead.
workers: 2
scheduler_address: null
memory_limit: auto
progress: true
