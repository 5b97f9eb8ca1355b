//! Rolling every push policy out on a dataset heap and measuring the §IV metrics.
