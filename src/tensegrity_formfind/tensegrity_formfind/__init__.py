"""Form-finding, stiffness and sizing of tensegrity structures with finite nodes (thesis
ch. 3), and the form_find service.
"""
