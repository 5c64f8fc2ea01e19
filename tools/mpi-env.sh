# Sourced by the tools: lets Open MPI run as root (containers, CI) and on more ranks than cores.
if [[ $(id -u) -eq 0 ]]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
export OMPI_MCA_rmaps_base_oversubscribe=1
# No core binding: Open MPI binds the ranks of each mpirun to cores from core 0 on, knowing nothing
# of other mpiruns, so two 1-rank runs at once (ctest -j 2, a campaign beside a test) shared core 0
# while core 1 idled. The kernel's scheduler spreads unbound ranks over the free cores.
export OMPI_MCA_hwloc_base_binding_policy=${OMPI_MCA_hwloc_base_binding_policy:-none}
# Shared-memory transport only on one machine; avoids slow TCP/openib probing in containers.
export OMPI_MCA_btl=${OMPI_MCA_btl:-self,vader}
export OMPI_MCA_btl_vader_single_copy_mechanism=${OMPI_MCA_btl_vader_single_copy_mechanism:-none}
export PARDEM_PYTHON=${PARDEM_PYTHON:-/usr/bin/python3}
