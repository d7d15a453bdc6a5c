this is not <robot> xml
