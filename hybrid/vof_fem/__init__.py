"""vof_fem"""
