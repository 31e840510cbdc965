# Parameters of the form_find service node.
/**:
  ros__parameters: {}
